"""The Gymnasium environment: API conformance, determinism, vectorisation and robustness."""

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hev_env
from hev_env.envs import ENV_ID, PowerSplitHEVEnv
from hev_env.envs import observation as OBS

SHORT = "stop_and_go"  # 153 s: 153 steps at the default 1 s control step


def rollout(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(np.concatenate([obs, [r]]))
        if term or trunc:
            break
    return np.concatenate(out)


def test_registered_on_import_and_made_by_both_ids():
    assert ENV_ID in gym.registry
    env = gym.make(ENV_ID, cycle=SHORT)
    assert isinstance(env.unwrapped, PowerSplitHEVEnv)
    env2 = gym.make("hev_env:hev_env/PowerSplitHEV-v0", cycle=SHORT)
    assert isinstance(env2.unwrapped, PowerSplitHEVEnv)
    hev_env._register()  # idempotent


@pytest.mark.parametrize("continuous", [True, False])
def test_gymnasium_env_checker_passes_without_warnings(continuous):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(PowerSplitHEVEnv(cycle=SHORT, continuous=continuous), skip_render_check=True)


@pytest.mark.parametrize("continuous", [True, False])
def test_stable_baselines3_env_checker_passes_without_warnings(continuous):
    sb3_check = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check.check_env(PowerSplitHEVEnv(cycle=SHORT, continuous=continuous), warn=True)


def test_discrete_actions_are_engine_off_then_powers_in_split_then_parallel_mode():
    env = PowerSplitHEVEnv(cycle=SHORT, continuous=False, power_levels=5)
    assert env.action_space == gym.spaces.Discrete(11)  # the Escape has a generator brake
    p_max = env.actions.max_power_w
    assert env.actions.command(0) == (0.0, False)
    assert env.actions.command(np.int64(5)) == (pytest.approx(p_max), False)
    assert env.actions.command(np.array([6])) == (pytest.approx(4000.0), True)
    for k in range(11):  # a command maps back to the action that gave it
        assert env.action_for(hev_env.control.SupervisoryCommand(*env.actions.command(k))) == k
    env.reset(seed=0)
    for _ in range(10):  # into the first launch
        _, _, _, _, info = env.step(3)
    assert info["engine_power_request_w"] == pytest.approx(4000.0 + 2 * (p_max - 4000.0) / 4)
    assert info["speed_mps"] > 0
    for bad in (11, -1, 0.5, [1, 2]):
        with pytest.raises(ValueError, match="integer 0 to 10"):
            env.step(bad)


def test_episode_length_is_the_cycle_over_the_control_step():
    env = PowerSplitHEVEnv(cycle=SHORT)
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, term, trunc, info = env.step(np.array([0.2, -1.0], dtype=np.float32))
        steps += 1
        done = term or trunc
    assert trunc and not term and steps == 153
    env2 = PowerSplitHEVEnv(cycle=SHORT, control_dt_s=0.5)
    env2.reset(seed=0)
    assert env2.session.n_rows == 306


def test_identical_seeds_give_identical_episodes():
    rng = np.random.default_rng(3)
    actions = rng.uniform(-1, 1, (60, 2)).astype(np.float32)
    randomize = {"soc_initial": (0.5, 0.7), "mass_fraction": (-0.05, 0.05), "grade": (-0.02, 0.02),
                 "ambient_temp_c": (0, 35), "speed_scale": (0.9, 1.1)}
    a = rollout(PowerSplitHEVEnv(cycle="random", randomize=randomize), actions, seed=11)
    b = rollout(PowerSplitHEVEnv(cycle="random", randomize=randomize), actions, seed=11)
    c = rollout(PowerSplitHEVEnv(cycle="random", randomize=randomize), actions, seed=12)
    np.testing.assert_array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)


def test_reward_is_the_sum_of_its_terms_and_info_is_physical():
    env = PowerSplitHEVEnv(cycle=SHORT)
    env.reset(seed=0)
    for _ in range(30):
        obs, r, term, trunc, info = env.step(np.array([0.5, -1.0], dtype=np.float32))
    assert r == pytest.approx(sum(info["reward_terms"].values()))
    assert info["reward_terms"]["fuel"] == pytest.approx(-info["fuel_g"])
    assert all(type(v) is float for v in info["reward_terms"].values())  # printed as plain numbers
    assert "np." not in repr(info["reward_terms"])
    assert info["mode"] in hev_env.plant.MODE_NAMES
    phys = OBS.unscale(obs)
    assert phys[OBS.NAMES.index("soc")] == pytest.approx(info["soc"], abs=1e-6)
    assert phys[OBS.NAMES.index("speed")] == pytest.approx(info["speed_mps"], abs=1e-5)


def test_fuel_and_battery_terms_add_up_to_the_soc_corrected_fuel():
    """The episode's fuel + battery terms are minus the benchmark's SOC-corrected fuel [g], and
    the sparse terminal_soc term books the same battery energy at once at the end."""
    env = PowerSplitHEVEnv(cycle=SHORT, reward_weights={"terminal_soc": 1.0})
    env.reset(seed=0)
    done, fuel, battery, step = False, 0.0, 0.0, 0
    while not done:
        engine = 0.3 if (step // 10) % 2 else -1.0  # EV and charging in turn: the battery term takes both signs
        _, _, term, trunc, info = env.step(np.array([engine, -1.0], dtype=np.float32))
        fuel += info["reward_terms"]["fuel"]
        battery += info["reward_terms"]["battery"]
        done, step = term or trunc, step + 1
    m = env.session.metrics()
    lhv = env.session.vehicle.engine.fuel_lhv_mj_per_kg * 1e6
    battery_fuel_g = m["battery_energy_used_kj"] * 1e3 / (m["soc_correction_efficiency"] * lhv) * 1e3
    assert fuel == pytest.approx(-m["fuel_kg"] * 1e3, rel=1e-9)
    assert battery == pytest.approx(-battery_fuel_g, rel=1e-6)
    assert info["reward_terms"]["terminal_soc"] == pytest.approx(battery, rel=1e-9)


def test_options_pick_the_cycle_and_soc():
    env = PowerSplitHEVEnv(cycle=SHORT)
    _, info = env.reset(seed=0, options={"cycle": "hwfet", "soc_initial": 0.5})
    assert info["cycle"] == "hwfet" and info["soc"] == 0.5
    with pytest.raises(ValueError, match="not known"):
        env.reset(options={"cylce": "udds"})


def test_infeasible_requests_are_corrected_and_reported():
    env = PowerSplitHEVEnv(cycle=SHORT)
    env.reset(seed=0, options={"soc_initial": 0.36})
    seen = set()
    for _ in range(80):  # engine off at a low SOC, brake request in EV
        _, _, _, _, info = env.step(np.array([-1.0, 1.0], dtype=np.float32))
        seen.update(info["overrides"])
    assert {"engine_forced_on", "gen_brake_refused"} <= seen


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [0.0, np.inf], [0.1]])
def test_non_finite_or_malformed_actions_raise(bad):
    env = PowerSplitHEVEnv(cycle=SHORT)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array(bad, dtype=np.float32))


def test_bad_arguments_are_named():
    with pytest.raises(hev_env.ConfigError, match="randomize: 'mass'"):
        PowerSplitHEVEnv(randomize={"mass": (0, 1)})
    with pytest.raises(hev_env.ConfigError, match="reward_weights: 'fule'"):
        PowerSplitHEVEnv(reward_weights={"fule": 1.0})
    with pytest.raises(ValueError, match="render_mode"):
        PowerSplitHEVEnv(render_mode="ascii")


@pytest.mark.parametrize("kwargs, act", [({"cycle": SHORT}, np.array([0.4, -1.0], dtype=np.float32)),
                                         ({"cycle": "synthetic", "continuous": False}, 7)])
def test_pickling_mid_episode_continues_identically(kwargs, act):
    env = PowerSplitHEVEnv(**kwargs)
    env.reset(seed=5)
    for _ in range(10):
        env.step(act)
    clone = pickle.loads(pickle.dumps(env))
    a, b = env.step(act), clone.step(act)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1]
    np.testing.assert_array_equal(env.session.cycle.speed_mps, clone.session.cycle.speed_mps)


def test_the_soc_term_prices_the_distance_from_the_target_at_speed():
    from hev_env.envs.reward import RewardWeights, reward_terms

    w = RewardWeights()
    args = dict(fuel_g=0.0, overrides=0, speed_error=0.0, starts=0, episode_battery_fuel_g=0.0, ended=False)
    assert reward_terms(w, battery_fuel_g=0.0, soc=0.55, target=0.55, **args)["soc"] == 0.0
    assert reward_terms(w, battery_fuel_g=0.0, soc=0.6, target=0.55, **args)["soc"] == pytest.approx(-w.soc * 0.05**2)
    assert reward_terms(w, battery_fuel_g=-2.0, soc=0.6, target=0.6, **args)["battery"] == 2.0  # charging earns

    env = PowerSplitHEVEnv(cycle=SHORT)  # the env's target is the shared SocTarget of its weights
    env.reset(seed=0)
    target = env._soc_target
    assert (target.at_rest, target.regen_reserve) == (w.soc_target, w.regen_reserve)
    v, bat = env.vehicle, env.vehicle.battery
    ocv = np.interp(0.6, bat.open_circuit_voltage.x, bat.open_circuit_voltage.y)
    assert target.kinetic_soc_per_v2 == pytest.approx(0.5 * v.vehicle.test_mass_kg / (bat.capacity_ah * 3600 * ocv))

def test_a_discrete_policy_maps_back_only_to_a_vehicle_it_fits():
    from hev_env.envs.actions import ActionMap

    space = PowerSplitHEVEnv(cycle=SHORT, continuous=False, power_levels=6).action_space
    m = ActionMap.for_space(space, 99e3, has_gen_brake=True)
    assert m.power_w.size == 13 and m.gen_brake.sum() == 6
    with pytest.raises(ValueError, match="generator brake"):
        ActionMap.for_space(gym.spaces.Discrete(12), 99e3, has_gen_brake=True)
    for bad in (True, 1, 201, 2.5):
        with pytest.raises(ValueError, match="power_levels"):
            ActionMap(99e3, True, continuous=False, power_levels=bad)


def test_rgb_array_render():
    env = PowerSplitHEVEnv(cycle=SHORT, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.array([0.3, -1.0], dtype=np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3 and frame.shape[0] > 100


@pytest.mark.parametrize("vector", ["sync", "async"])
def test_gymnasium_vector_envs(vector):
    make = (lambda: gym.make(ENV_ID, cycle=SHORT))
    cls = gym.vector.SyncVectorEnv if vector == "sync" else gym.vector.AsyncVectorEnv
    envs = cls([make, make])
    try:
        obs, _ = envs.reset(seed=[1, 2])
        assert obs.shape == (2, OBS.SIZE)
        for _ in range(5):
            obs, r, term, trunc, _ = envs.step(envs.action_space.sample())
        assert np.isfinite(obs).all() and np.isfinite(r).all()
    finally:
        envs.close()


@pytest.mark.parametrize("kind", ["dummy", "subproc"])
def test_stable_baselines3_vec_envs(kind):
    vec = pytest.importorskip("stable_baselines3.common.vec_env")
    make = (lambda: PowerSplitHEVEnv(cycle=SHORT))
    envs = (vec.DummyVecEnv if kind == "dummy" else vec.SubprocVecEnv)([make, make])
    try:
        envs.seed(0)
        obs = envs.reset()
        for _ in range(5):
            obs, r, done, info = envs.step(np.stack([envs.action_space.sample() for _ in range(2)]))
        assert obs.shape == (2, OBS.SIZE) and np.isfinite(r).all()
    finally:
        envs.close()


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1),
       mass=st.floats(-0.1, 0.15), grade=st.floats(-0.05, 0.05), ambient=st.floats(-10, 40),
       scale=st.floats(0.8, 1.2), soc=st.floats(0.4, 0.8), mu=st.floats(0.3, 1.0))
def test_random_actions_and_parameters_never_produce_nan(seed, mass, grade, ambient, scale, soc, mu):
    env = PowerSplitHEVEnv(cycle=SHORT, mu_road=mu, randomize={
        "mass_fraction": (mass, mass), "grade": (grade, grade), "ambient_temp_c": (ambient, ambient),
        "speed_scale": (scale, scale), "soc_initial": (soc, soc)})
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    for _ in range(60):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert np.isfinite(obs).all() and np.isfinite(r)
        assert env.observation_space.contains(obs)
        if term or trunc:
            break


def test_the_rule_based_vsc_through_the_env_matches_simulate():
    """The same controller through the environment and through simulate(): the same fuel."""
    from hev_agents.rule_based import RuleBasedVSC

    env = PowerSplitHEVEnv(cycle=SHORT)
    env.reset(seed=0)
    rule = RuleBasedVSC()
    rule.reset(env.vehicle, env.session.cycle, env.control_dt_s)
    fuel, done = 0.0, False
    while not done:
        _, _, term, trunc, info = env.step(env.action_for(rule.act(env.supervisory_input())))
        fuel += info["fuel_g"]
        done = term or trunc
    reference = hev_env.simulate("escape_hybrid_2005", SHORT, "rule").metrics["fuel_kg"] * 1e3
    assert fuel == pytest.approx(reference, rel=1e-3)


def test_synthetic_cycles_are_fresh_each_episode_and_follow_the_seed():
    env = PowerSplitHEVEnv(cycle="random", training_cycles=["synthetic"])
    env.reset(seed=3)
    first = env.session.cycle.speed_mps.copy()
    env.reset()
    assert not np.array_equal(env.session.cycle.speed_mps, first)
    env.reset(seed=3)
    np.testing.assert_array_equal(env.session.cycle.speed_mps, first)
    _, info = PowerSplitHEVEnv(cycle="synthetic").reset(seed=3)
    assert info["cycle"] == "synthetic"
    urban = PowerSplitHEVEnv(cycle="urban")  # the urban style: its own draws from the same stream
    _, info = urban.reset(seed=3)
    assert info["cycle"] == "urban" and not np.array_equal(urban.session.cycle.speed_mps[:300], first[:300])
    mixed = PowerSplitHEVEnv(cycle="random", training_cycles=["urban", "synthetic"])
    drawn = {mixed.reset(seed=s)[1]["cycle"] for s in range(6)}
    assert drawn == {"urban", "synthetic"}
    _, info = mixed.reset(options={"cycle": "urban"})
    assert info["cycle"] == "urban"


def test_a_floor_on_engine_power_keeps_a_running_engine_out_of_light_load():
    env = PowerSplitHEVEnv(cycle=SHORT, action_min_power_w=10000.0)
    m = env.actions
    assert m.command(np.array([0.0, -1.0])) == (0.0, False)  # off stays off
    assert m.command(np.array([1e-9, -1.0]))[0] == pytest.approx(10000.0)
    assert m.command(np.array([1.0, -1.0]))[0] == pytest.approx(m.max_power_w)
    for power in (1500.0, 10000.0, 50000.0):  # a command maps to the nearest power the agent can ask
        assert m.command(env.action_for(hev_env.control.SupervisoryCommand(power)))[0] == pytest.approx(max(power, 10000.0), abs=1.0)
    with pytest.raises(ValueError, match="action_min_power_w"):
        PowerSplitHEVEnv(cycle=SHORT, action_min_power_w=2e5)


def test_the_ftp75_soak_is_a_time_jump_and_the_engine_temperature_is_observed():
    """FTP-75: 1874 steps of 1 s, none while parked; the engine temperature is in the observation
    and in info, and it is lower after the soak than before it."""
    env = PowerSplitHEVEnv(cycle="ftp75")
    obs, info = env.reset(seed=0)
    temp_index = OBS.NAMES.index("engine_temp")
    assert OBS.unscale(obs)[temp_index] == pytest.approx(25.0, abs=0.01)  # a cold start at the ambient
    assert OBS.unscale(obs)[OBS.NAMES.index("warm_up")] == 1.0
    steps, temps = 0, []
    done = False
    while not done:
        obs, _, term, trunc, info = env.step(np.array([0.2, -1.0], np.float32))
        temps.append(OBS.unscale(obs)[temp_index])
        steps += 1
        done = term or trunc
    assert steps == 1874 and not term
    assert temps[1369] < temps[1367] - 1.0  # the soak cooled it (between the rows of 1368 and 1370 s)
    assert info["engine_temp_c"] == pytest.approx(temps[-1], abs=0.1)


def test_reset_options_set_the_engine_temperature():
    env = PowerSplitHEVEnv(cycle=SHORT)
    obs, _ = env.reset(options={"engine_temp_c": 90.0})
    assert OBS.unscale(obs)[OBS.NAMES.index("engine_temp")] == pytest.approx(90.0, abs=0.01)
    assert OBS.unscale(obs)[OBS.NAMES.index("warm_up")] == 0.0
    with pytest.raises(hev_env.ConfigError, match="engine_temp_c"):
        env.reset(options={"engine_temp_c": "hot"})
