"""The batched environment: one compiled call per step, exactly the single env's numbers."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers.common import TimeLimit

import hev_env
from hev_env import Cycle, ConfigError
from hev_env.envs import ENV_ID, PowerSplitHEVEnv, PowerSplitHEVVectorEnv, run_episodes
from hev_env.envs import observation as OBS

# two cycles of different lengths, so that episodes end at different steps within one batch
BLIP = Cycle(name="blip", time_s=np.array([0.0, 5.0, 20.0, 35.0, 41.0]), speed_mps=np.array([0.0, 0.0, 12.0, 0.0, 0.0]),
             grade=np.zeros(5))
KWARGS = dict(cycle="random", training_cycles=("stop_and_go", BLIP),
              randomize={"soc_initial": (0.5, 0.7), "mass_fraction": (-0.05, 0.05)})


def assert_same(a, b, where="") -> None:
    """Equal to the last bit, with the same keys, masks and dtypes."""
    if isinstance(a, tuple):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert set(a) == set(b), f"{where}: keys differ by {set(a) ^ set(b)}"
        for key in a:
            assert_same(a[key], b[key], f"{where}/{key}")
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert b.dtype == object and a.shape == b.shape, where
        for x, y in zip(a, b):
            assert (np.array_equal(x, y) if isinstance(x, np.ndarray) else x == y), f"{where}: {x!r} != {y!r}"
    else:
        assert np.asarray(a).dtype == np.asarray(b).dtype, f"{where}: {np.asarray(a).dtype} != {np.asarray(b).dtype}"
        assert np.array_equal(a, b), f"{where}: {a} != {b}"


def test_made_by_make_vec_through_the_vector_entry_point():
    vec = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", cycle="stop_and_go")
    assert isinstance(vec.unwrapped, PowerSplitHEVVectorEnv) and vec.num_envs == 3
    single = PowerSplitHEVEnv(cycle="stop_and_go")
    assert vec.single_observation_space == single.observation_space
    assert vec.single_action_space == single.action_space
    assert vec.observation_space.shape == (3, OBS.SIZE) and vec.action_space.shape == (3, 2)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, info = vec.reset(seed=0)
    assert obs.shape == (3, OBS.SIZE) and obs.dtype == np.float32 and vec.observation_space.contains(obs)
    assert info["_soc"].all()
    vec.close()


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_each_vehicle_computes_exactly_what_a_single_env_computes(mode):
    """Against Gymnasium's SyncVectorEnv of single envs: observations, rewards, ends and infos
    (masks, final_obs and final_info included) equal to the last bit, through episodes of
    different lengths, randomised masses and initial SOCs, and both autoreset modes."""
    n = 3
    vec = PowerSplitHEVVectorEnv(n, autoreset_mode=mode, **KWARGS)
    ref = gym.vector.SyncVectorEnv([lambda: PowerSplitHEVEnv(**KWARGS) for _ in range(n)], autoreset_mode=mode)
    assert_same(vec.reset(seed=7), ref.reset(seed=7), "reset")
    rng = np.random.default_rng(0)
    ends = np.zeros(n, dtype=int)
    for t in range(260):
        actions = rng.uniform(-0.4, 1.0, size=(n, 2)).astype(np.float32)
        got, want = vec.step(actions), ref.step(actions)
        for a, b, name in zip(got, want, ("obs", "reward", "terminated", "truncated", "info")):
            assert_same(a, b, f"step {t} {name}")
        ends += got[2] | got[3]
    assert (ends >= 2).all() and len(set(ends)) > 1, ends  # several episodes each, of different lengths


def test_a_cycle_with_a_soak_and_discrete_actions_match_the_single_env():
    """FTP-75 (its 10 min soak jumps the slow states between phases) on the discrete action space:
    vehicle 1 of a batch against a single env with vehicle 1's seed."""
    vec = PowerSplitHEVVectorEnv(2, cycle="ftp75", continuous=False)
    single = PowerSplitHEVEnv(cycle="ftp75", continuous=False)
    obs, _ = vec.reset(seed=10)
    one, _ = single.reset(seed=11)
    np.testing.assert_array_equal(obs[1], one)
    rng = np.random.default_rng(1)
    done = False
    while not done:
        actions = rng.integers(0, vec.single_action_space.n, size=2)
        obs, reward, term, trunc, info = vec.step(actions)
        one, r, t1, t2, i1 = single.step(actions[1])
        np.testing.assert_array_equal(obs[1], one)
        assert reward[1] == r and term[1] == t1 and trunc[1] == t2
        assert info["engine_temp_c"][1] == i1["engine_temp_c"]
        done = t1 or t2
    assert trunc[1] and i1["time_s"] == single.session.cycle.duration_s


WALL = Cycle(name="wall", time_s=np.array([0.0, 60.0]), speed_mps=np.zeros(2), grade=np.full(2, 0.6))  # rolls back


def lockstep(vec, ref, actions, steps):
    """Step both with the same actions, asserting the same results; the results of the last step."""
    for t in range(steps):
        got, want = vec.step(actions), ref.step(actions)
        assert_same(got, want, f"step {t}")
    return got


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_a_failing_vehicle_ends_alone_with_its_reason(mode):
    """Vehicle 1 on a 60 % grade rolls back until the plant gives up; the others drive on. Every
    step, the failing one included, equals SyncVectorEnv's of single envs."""
    vec = PowerSplitHEVVectorEnv(3, cycle="stop_and_go", autoreset_mode=mode)
    ref = gym.vector.SyncVectorEnv([lambda: PowerSplitHEVEnv(cycle="stop_and_go") for _ in range(3)],
                                   autoreset_mode=mode)
    assert_same(vec.reset(seed=0), ref.reset(seed=0))
    again = {"reset_mask": np.array([False, True, False]), "cycle": WALL}
    assert_same(vec.reset(options=dict(again)), ref.reset(options=dict(again)))
    actions = np.tile(np.array([-1.0, -1.0], dtype=np.float32), (3, 1))
    for step in range(30):
        got, want = vec.step(actions), ref.step(actions)
        assert_same(got, want, f"step {step}")
        if got[2].any():
            break
    obs, reward, term, trunc, info = got
    assert term.tolist() == [False, True, False] and not trunc.any()
    failure = info["final_info"] if mode == AutoresetMode.SAME_STEP else info
    assert "rolls backwards" in failure["failure"][1] and failure["_failure"].tolist() == [False, True, False]
    assert np.isfinite(obs).all() and np.isfinite(reward).all()
    obs, reward, term, trunc, info = lockstep(vec, ref, actions, 3)  # vehicle 1 drives its next episode
    assert info["time_s"][1] > 0.0 and info["cycle"][1] == "stop_and_go"


def test_vehicles_ending_together_and_the_time_limit_match_gymnasium():
    """Every vehicle ending in the same step (no keys that no vehicle has), and max_episode_steps
    exactly as TimeLimit on a single env, in both autoreset modes."""
    for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
        vec = PowerSplitHEVVectorEnv(2, cycle=BLIP, autoreset_mode=mode, max_episode_steps=15,
                                     reward_weights={"terminal_soc": 1.0, "battery": 0.0})
        # (gymnasium's own class: importing rl_zoo3, as another test does, replaces gym.wrappers.TimeLimit)
        ref = gym.vector.SyncVectorEnv([lambda: TimeLimit(PowerSplitHEVEnv(
            cycle=BLIP, reward_weights={"terminal_soc": 1.0, "battery": 0.0}), 15) for _ in range(2)],
            autoreset_mode=mode)
        assert_same(vec.reset(seed=3), ref.reset(seed=3))
        lockstep(vec, ref, np.full((2, 2), 0.4, dtype=np.float32), 40)  # 15-step episodes, and 41 s of BLIP
        vec = PowerSplitHEVVectorEnv(2, cycle=BLIP, autoreset_mode=mode)
        ref = gym.vector.SyncVectorEnv([lambda: PowerSplitHEVEnv(cycle=BLIP) for _ in range(2)], autoreset_mode=mode)
        assert_same(vec.reset(seed=3), ref.reset(seed=3))
        lockstep(vec, ref, np.full((2, 2), 0.4, dtype=np.float32), 45)  # both end at step 41 together


def test_a_batch_pickles_mid_episode_and_goes_on_the_same():
    import pickle

    vec = PowerSplitHEVVectorEnv(2, **KWARGS)
    vec.reset(seed=1)
    actions = np.full((2, 2), 0.3, dtype=np.float32)
    for _ in range(10):
        vec.step(actions)
    clone = pickle.loads(pickle.dumps(vec))
    for _ in range(60):
        assert_same(vec.step(actions), clone.step(actions))


def test_a_reset_refused_part_way_leaves_every_vehicle_consistent():
    """Vehicle 1's reset is refused (its drawn SOC is beyond the battery's limit) after vehicle 0's
    succeeded: vehicle 0 drives its new episode exactly as a single env, vehicle 1 its old one."""
    kwargs = dict(cycle="stop_and_go", randomize={"soc_initial": (0.5, 0.99)})
    probe, good, bad = PowerSplitHEVEnv(**kwargs), [], []
    for seed in range(40):
        try:
            probe.reset(seed=seed)
            good.append(seed)
        except ConfigError:
            bad.append(seed)
    vec = PowerSplitHEVVectorEnv(2, **kwargs)
    vec.reset(seed=[good[0], good[1]])
    actions = np.full((2, 2), 0.3, dtype=np.float32)
    before = PowerSplitHEVEnv(**kwargs)
    before.reset(seed=good[1])
    for _ in range(5):
        vec.step(actions)
        before.step(actions[1])
    with pytest.raises(ConfigError, match="soc = 0.9.* is not allowed"):
        vec.reset(seed=[good[2], bad[0]])
    single = PowerSplitHEVEnv(**kwargs)
    one, _ = single.reset(seed=good[2])
    for _ in range(20):
        obs = vec.step(actions)[0]
        one = single.step(actions[0])[0]
        old = before.step(actions[1])[0]
        np.testing.assert_array_equal(obs[0], one)
        np.testing.assert_array_equal(obs[1], old)


@pytest.mark.parametrize("seed", [1.5, True, "ab", [1, -1], [1, 2, 3]])
def test_bad_seeds_get_one_clear_message(seed):
    vec = PowerSplitHEVVectorEnv(2, cycle=BLIP)
    with pytest.raises(ConfigError, match="seed = .* is not allowed: expected None, a whole number >= 0, or a list of 2"):
        vec.reset(seed=seed)
    vec.reset(seed=np.array([1, 2]))  # numpy integers are whole numbers


def test_bad_actions_name_the_vehicle():
    vec = PowerSplitHEVVectorEnv(4, cycle="stop_and_go")
    vec.reset(seed=0)
    actions = np.zeros((4, 2), dtype=np.float32)
    actions[2, 1] = np.nan
    with pytest.raises(ConfigError, match=r"action of vehicle 2 = \[0\.0, nan\] is not allowed"):
        vec.step(actions)
    with pytest.raises(ConfigError, match=r"actions of shape \(3, 2\) and type float64 are not allowed: expected numbers of shape \(4, 2\)"):
        vec.step(np.zeros((3, 2)))
    discrete = PowerSplitHEVVectorEnv(2, cycle="stop_and_go", continuous=False)
    discrete.reset(seed=0)
    with pytest.raises(ConfigError, match=r"action of vehicle 1 = 999 is not allowed: expected an integer 0 to"):
        discrete.step(np.array([0, 999]))


@pytest.mark.parametrize("kwargs, message", [
    (dict(num_envs=0), "num_envs = 0 is not allowed"),
    (dict(num_envs=2.5), "num_envs = 2.5 is not allowed"),
    (dict(autoreset_mode="sometimes"), "autoreset_mode = 'sometimes' is not allowed: expected one of next_step"),
    (dict(render_mode="human"), "render_mode = 'human' is not allowed for the batched environment"),
    (dict(max_episode_steps=0), "max_episode_steps = 0 is not allowed"),
    (dict(soc_initial="high"), "soc_initial"),
])
def test_bad_arguments_get_one_clear_message(kwargs, message):
    with pytest.raises((ConfigError, ValueError), match=message):
        PowerSplitHEVVectorEnv(**{"num_envs": 2, **kwargs}).reset(seed=0)


def test_reset_mask_and_the_disabled_autoreset():
    vec = PowerSplitHEVVectorEnv(2, cycle=BLIP, autoreset_mode="disabled", max_episode_steps=10)
    with pytest.raises(ConfigError, match="needs every vehicle reset once first"):
        vec.reset(options={"reset_mask": np.array([True, False])})
    vec.reset(seed=0)
    actions = np.zeros((2, 2), dtype=np.float32)
    for step in range(10):
        _, _, term, trunc, info = vec.step(actions)
    assert trunc.all() and not term.any() and info["time_s"].tolist() == [10.0, 10.0]  # max_episode_steps
    with pytest.raises(RuntimeError, match="vehicle 0's episode has ended"):
        vec.step(actions)
    obs, info = vec.reset(options={"reset_mask": np.array([True, False])})
    assert info["_time_s"].tolist() == [True, False]
    with pytest.raises(RuntimeError, match="vehicle 1's episode has ended"):
        vec.step(actions)
    with pytest.raises(ConfigError, match="reset_mask"):
        vec.reset(options={"reset_mask": np.array([1, 0])})


def test_infos_are_copies_not_views_of_the_batch():
    vec = PowerSplitHEVVectorEnv(2, cycle="stop_and_go")
    vec.reset(seed=0)
    actions = np.full((2, 2), 0.3, dtype=np.float32)
    _, _, _, _, first = vec.step(actions)
    fuel, speed = first["fuel_g"].copy(), first["speed_mps"].copy()
    for _ in range(20):
        vec.step(actions)
    np.testing.assert_array_equal(first["fuel_g"], fuel)
    np.testing.assert_array_equal(first["speed_mps"], speed)


def test_the_torque_split_design_asks_the_engine_for_a_share_of_the_demand():
    """action_mode="torque_split": u = a0 + 1 times the driver's wheel power demand after the last
    step, in the single env and (equal to the bit) in the batch; the rule's commands round-trip."""
    env = PowerSplitHEVEnv(cycle="stop_and_go", action_mode="torque_split")
    env.reset(seed=0)
    rng = np.random.default_rng(3)
    seen = 0
    for _ in range(80):
        demand = env.session.inputs().demand_power_w
        a0 = float(np.float32(rng.uniform(-1.0, 1.0)))  # (the action is float32)
        _, _, _, _, info = env.step(np.array([a0, -1.0], dtype=np.float32))
        assert info["engine_power_request_w"] == (a0 + 1.0) * max(demand, 0.0)
        seen += demand > 1000.0
    assert seen > 10  # the car was driven
    command = hev_env.control.SupervisoryCommand(3000.0, False)
    demand = env.session.inputs().demand_power_w
    if demand > 1500.0:
        a = env.action_for(command)
        assert env.actions.command(a, demand)[0] == pytest.approx(3000.0, rel=1e-6)
    kw = dict(cycle="random", training_cycles=("stop_and_go", BLIP), action_mode="torque_split")
    vec = PowerSplitHEVVectorEnv(2, **kw)
    ref = gym.vector.SyncVectorEnv([lambda: PowerSplitHEVEnv(**kw) for _ in range(2)])
    assert_same(vec.reset(seed=2), ref.reset(seed=2))
    for t in range(60):
        actions = rng.uniform(-1.0, 1.0, size=(2, 2)).astype(np.float32)
        assert_same(vec.step(actions), ref.step(actions), f"step {t}")
    with pytest.raises(ConfigError, match="action_mode = 'torque_split' is a continuous action"):
        PowerSplitHEVEnv(action_mode="torque_split", continuous=False)
    with pytest.raises(ConfigError, match="action_mode = 'share' is not allowed: expected one of engine_power, torque_split"):
        PowerSplitHEVEnv(action_mode="share")


def test_ctrl_c_while_stepping_is_a_keyboard_interrupt():
    """The signal waits for the compiled call: raised inside numba's argument unboxing it would
    surface as a TypeError."""
    import os
    import signal
    import threading

    vec = PowerSplitHEVVectorEnv(8, cycle="ftp75")
    vec.reset(seed=0)
    actions = np.zeros((8, 2), dtype=np.float32)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # (an earlier test's Ray may have its own)
    try:
        for trial in range(20):
            threading.Timer(0.005 + 0.002 * trial, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
            with pytest.raises(KeyboardInterrupt):
                for _ in range(2000):
                    vec.step(actions)
    finally:
        signal.signal(signal.SIGINT, previous)
    vec.step(actions)  # and the batch steps on


@pytest.mark.parametrize("mode", ["engine_power", "equivalence_factor"])
def test_run_episodes_gives_what_single_envs_give_cycle_by_cycle(mode):
    """One batch of four cycles of different lengths, one of them failing (the wall), against a
    single env per cycle driven by the same row-wise policy: equal to the last bit; the vehicles
    that end first wait for the rest."""
    weights = np.random.default_rng(7).normal(scale=0.5, size=(OBS.SIZE, 2 if mode == "engine_power" else 1))

    def policy(obs):  # a deterministic function of each row alone
        return np.tanh(obs.astype(np.float64) @ weights).astype(np.float32)

    cycles = ["stop_and_go", BLIP, WALL, "synthetic:3"]
    got = run_episodes(policy, cycles, seed=0, action_mode=mode, ambient_temp_c=10.0)
    for cycle, drive in zip(cycles, got):
        env = PowerSplitHEVEnv(cycle=cycle, action_mode=mode, ambient_temp_c=10.0)
        obs, _ = env.reset(seed=0)
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(policy(obs[None, :])[0])
            done = term or trunc
        want = {**env.session.fuel_metrics(), "terminated": term, "failure": info.get("failure")}
        np.testing.assert_equal(drive, want, err_msg=str(getattr(cycle, "name", cycle)))  # (NaN: the wall's 0 km)
    assert [d["terminated"] for d in got] == [False, False, True, False] and "rolls backwards" in got[2]["failure"]
    assert got[0]["duration_s"] != got[1]["duration_s"] != got[3]["duration_s"]
    for cycles, words in (([], "expected a non-empty list"), ("ftp75", "expected a non-empty list"),
                          (["random"], "'random' is not a cycle to drive")):
        with pytest.raises(ConfigError, match=words):
            run_episodes(policy, cycles)
    with pytest.raises(ConfigError, match="seed = -1 is not allowed"):
        run_episodes(policy, [BLIP], seed=-1)
