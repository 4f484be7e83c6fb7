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


def test_gymnasium_env_checker_passes_without_warnings():
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(PowerSplitHEVEnv(cycle=SHORT), skip_render_check=True)


def test_stable_baselines3_env_checker_passes_without_warnings():
    sb3_check = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check.check_env(PowerSplitHEVEnv(cycle=SHORT), warn=True)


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
    assert info["mode"] in hev_env.plant.MODE_NAMES
    phys = OBS.unscale(obs)
    assert phys[OBS.NAMES.index("soc")] == pytest.approx(info["soc"], abs=1e-6)
    assert phys[OBS.NAMES.index("speed")] == pytest.approx(info["speed_mps"], abs=1e-5)


def test_terminal_soc_correction_at_the_end():
    env = PowerSplitHEVEnv(cycle=SHORT)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, info = env.step(np.array([-1.0, -1.0], dtype=np.float32))  # EV: uses the battery
        done = term or trunc
    assert info["reward_terms"]["terminal_soc"] < 0.0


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


def test_pickling_mid_episode_continues_identically():
    env = PowerSplitHEVEnv(cycle=SHORT)
    env.reset(seed=5)
    for _ in range(10):
        env.step(np.array([0.3, -1.0], dtype=np.float32))
    clone = pickle.loads(pickle.dumps(env))
    a = env.step(np.array([0.4, -1.0], dtype=np.float32))
    b = clone.step(np.array([0.4, -1.0], dtype=np.float32))
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1]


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
    from agents.rule_based import RuleBasedVSC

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
