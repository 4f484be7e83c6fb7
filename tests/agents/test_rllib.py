"""RLlib's new API stack on the batched environment (scripts/rllib_ppo.py): its env runners build
PowerSplitHEVVectorEnv through gymnasium.make_vec(..., vectorization_mode="vector_entry_point")."""

import importlib.util
import sys
from pathlib import Path

import pytest

pytest.importorskip("ray.rllib")
import ray  # noqa: E402

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "rllib_ppo.py"


def _script():
    spec = importlib.util.spec_from_file_location("rllib_ppo", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules["rllib_ppo"] = module
    spec.loader.exec_module(module)
    return module


def test_rllib_ppo_trains_on_the_batched_env_in_a_remote_runner():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    try:
        config = _script().config(env_runners=1, vehicles=4, env_config={"cycle": "stop_and_go"}, rollout=40)
        algo = config.build_algo()
        try:
            kinds = algo.env_runner_group.foreach_env_runner(
                lambda runner: (type(runner.env.unwrapped).__name__, runner.env.num_envs), local_env_runner=False)
            assert kinds == [("PowerSplitHEVVectorEnv", 4)]
            sampled = 0
            for _ in range(2):
                result = algo.train()
                sampled = result["env_runners"]["num_env_steps_sampled_lifetime"]
            assert sampled >= 2 * 4 * 40
        finally:
            algo.stop()
    finally:
        ray.shutdown()
