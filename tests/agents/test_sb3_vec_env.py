"""SB3's VecEnv over the batched environment: what DummyVecEnv of single envs gives, in one process."""

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize  # noqa: E402

from hev_agents.sb3_vec_env import BatchedVecEnv  # noqa: E402
from hev_env import Cycle  # noqa: E402
from hev_env.envs import PowerSplitHEVEnv, PowerSplitHEVVectorEnv  # noqa: E402
from hev_env.errors import ConfigError  # noqa: E402

BLIP = Cycle(name="blip", time_s=np.array([0.0, 5.0, 20.0, 35.0, 41.0]), speed_mps=np.array([0.0, 0.0, 12.0, 0.0, 0.0]),
             grade=np.zeros(5))
KWARGS = dict(cycle="random", training_cycles=("stop_and_go", BLIP), randomize={"soc_initial": (0.5, 0.7)})


def same_info(a: dict, b: dict) -> None:
    assert set(a) == set(b), set(a) ^ set(b)
    for key in a:
        if isinstance(a[key], np.ndarray):
            np.testing.assert_array_equal(a[key], b[key])
        else:
            assert a[key] == b[key], (key, a[key], b[key])


def test_the_batched_vec_env_gives_what_dummy_vec_env_gives():
    n = 3
    batched = BatchedVecEnv.make(n, **KWARGS)
    dummy = DummyVecEnv([lambda: PowerSplitHEVEnv(**KWARGS) for _ in range(n)])
    batched.seed(5)
    dummy.seed(5)
    np.testing.assert_array_equal(batched.reset(), dummy.reset())
    for a, b in zip(batched.reset_infos, dummy.reset_infos):
        same_info(a, b)
    rng = np.random.default_rng(2)
    ends = 0
    for _ in range(120):
        actions = rng.uniform(-0.3, 1.0, size=(n, 2)).astype(np.float32)
        batched.step_async(actions)
        dummy.step_async(actions)
        (o1, r1, d1, i1), (o2, r2, d2, i2) = batched.step_wait(), dummy.step_wait()
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        assert r1.dtype == r2.dtype and d1.tolist() == d2.tolist()
        for a, b in zip(i1, i2):
            same_info(a, b)
        for a, b in zip(batched.reset_infos, dummy.reset_infos):
            same_info(a, b)
        ends += int(d1.sum())
    assert ends >= 3  # terminal_observation and TimeLimit.truncated were compared
    assert batched.get_attr("control_dt_s") == [1.0] * n and batched.env_is_wrapped(object) == [False] * n
    batched.close()


def test_normalisation_and_monitoring_wrap_it():
    venv = VecNormalize(VecMonitor(BatchedVecEnv.make(2, cycle=BLIP)), gamma=0.99)
    venv.seed(0)
    venv.reset()
    for _ in range(45):  # past the 41 s cycle's end: the monitor records an episode each
        obs, reward, done, info = venv.step(np.full((2, 2), 0.2, dtype=np.float32))
        if done.any():
            break
    assert done.all() and all("episode" in i and i["TimeLimit.truncated"] for i in info)
    assert np.isfinite(obs).all()


def test_it_needs_same_step_autoreset():
    with pytest.raises(ConfigError, match="autoreset_mode='same_step'"):
        BatchedVecEnv(PowerSplitHEVVectorEnv(2, cycle=BLIP))
