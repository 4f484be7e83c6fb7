"""RLlib's new API stack on the batched environment (agents/rllib.py): its env runners build
PowerSplitHEVVectorEnv through gymnasium.make_vec(..., vectorization_mode="vector_entry_point"),
and hev train --algo rllib-ppo writes a policy that drives hev simulate and hev benchmark."""

import numpy as np
import pytest

pytest.importorskip("ray.rllib")
import ray  # noqa: E402

from hev_agents.cli import main  # noqa: E402
from hev_agents.policy import export_layers, load_policy  # noqa: E402
from hev_agents.rllib import actor_layers, deterministic_actions, ppo_config  # noqa: E402
from hev_env.envs import PowerSplitHEVEnv  # noqa: E402


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    yield
    ray.shutdown()


def test_rllib_ppo_trains_on_the_batched_env_in_a_remote_runner(local_ray, tmp_path):
    algo = ppo_config({"cycle": "stop_and_go"}, env_runners=1, vehicles=4, rollout=40).build_algo()
    try:
        kinds = algo.env_runner_group.foreach_env_runner(
            lambda runner: (type(runner.env.unwrapped).__name__, runner.env.num_envs), local_env_runner=False)
        assert kinds == [("PowerSplitHEVVectorEnv", 4)]
        for _ in range(2):
            result = algo.train()
        assert result["env_runners"]["num_env_steps_sampled_lifetime"] >= 2 * 4 * 40
        # the exported policy acts exactly as RLlib's module does, deterministically
        module = algo.get_module()
        single = PowerSplitHEVEnv(cycle="stop_and_go")
        weights, activations = actor_layers(module)
        export_layers(tmp_path, "ppo", weights, activations, "clip", single.action_space, 18, None, {})
        policy = load_policy(tmp_path)
        obs = np.random.default_rng(0).uniform(-1, 1, size=(20, 18)).astype(np.float32)
        want = deterministic_actions(module, obs)
        got = np.array([policy.act(o) for o in obs])
        np.testing.assert_allclose(got, want, atol=1e-5)  # float32 torch against float64 numpy
    finally:
        algo.stop()


def test_hev_train_rllib_ppo_writes_a_policy_that_drives(local_ray, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["train", "--algo", "rllib-ppo", "--timesteps", "200", "--n-envs", "4", "--env-runners", "1",
                 "--cycle", "stop_and_go", "--out", str(out), "--quiet"]) == 0
    assert (out / "policy.json").is_file() and (out / "progress.csv").read_text().count("\n") >= 2
    assert main(["simulate", "--cycle", "stop_and_go", "--controller", f"ppo:{out}"]) == 0
    assert main(["train", "--algo", "rllib-ppo", "--config", "x.yml", "--out", str(tmp_path / "b")]) == 2
    assert "--config: not for --algo rllib-ppo" in capsys.readouterr().err
