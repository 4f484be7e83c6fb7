"""Training smoke tests: a few hundred PPO steps, resume restores the step count and the
normalisation statistics exactly, a trained policy drives simulate()."""

import pickle

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from agents.cli import main  # noqa: E402
from agents.sb3 import train  # noqa: E402

SMALL = {"n_steps": 128, "batch_size": 64, "n_epochs": 1}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    config = out / "hp.yml"
    config.write_text("ppo:\n  policy: MlpPolicy\n  n_steps: 128\n  batch_size: 64\n  n_epochs: 1\n  normalize: true\n"
                      "  n_envs: 1\n  total_timesteps: 256\n  env_kwargs: {cycle: stop_and_go}\n"
                      "  eval_cycles: [stop_and_go]\n  eval_freq: 128\n  checkpoint_freq: 128\n")
    train("ppo", out / "r", config=config, progress=False)
    return out / "r"


def test_run_folder_records_everything(run):
    for name in ("config.yaml", "command.txt", "model.zip", "vecnormalize.pkl", "eval.csv", "checkpoint/model.zip"):
        assert (run / name).exists(), name
    assert "soc_corrected_mpg" in (run / "eval.csv").read_text()


def test_resume_restores_step_count_and_normalisation(run):
    from stable_baselines3 import PPO

    before = PPO.load(run / "checkpoint" / "model.zip")
    with open(run / "checkpoint" / "vecnormalize.pkl", "rb") as f:
        stats_before = pickle.load(f).obs_rms
    assert before.num_timesteps == 256
    train("ppo", run, timesteps=256, resume=True, progress=False)  # nothing left to do: a no-op continuation
    again = PPO.load(run / "checkpoint" / "model.zip")
    with open(run / "checkpoint" / "vecnormalize.pkl", "rb") as f:
        stats_again = pickle.load(f).obs_rms
    assert again.num_timesteps == 256
    np.testing.assert_array_equal(stats_before.mean, stats_again.mean)
    np.testing.assert_array_equal(stats_before.var, stats_again.var)
    assert stats_before.count == stats_again.count
    train("ppo", run, timesteps=384, resume=True, progress=False)
    assert PPO.load(run / "checkpoint" / "model.zip").num_timesteps == 384


def test_trained_policy_drives_simulate(run, capsys):
    assert main(["simulate", "--cycle", "stop_and_go", "--controller", f"ppo:{run}", "--json"]) == 0
    assert '"controller": "ppo:' in capsys.readouterr().out


def test_refuses_to_overwrite_a_run(run):
    with pytest.raises(Exception, match="already there"):
        train("ppo", run, progress=False)


def test_the_shipped_policy_drives_a_cycle():
    from importlib import resources

    from agents.sb3 import SHIPPED_POLICY
    from hev_env import simulate

    if not resources.files("agents").joinpath(SHIPPED_POLICY, "model.zip").is_file():
        pytest.skip("no shipped policy in this checkout")
    m = simulate("escape_hybrid_2005", "stop_and_go", "ppo").metrics
    assert np.isfinite(m["soc_corrected_mpg"]) and m["speed_error_rms_mps"] < 0.5
