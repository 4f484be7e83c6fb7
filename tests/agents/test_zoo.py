"""rl-baselines3-zoo can reproduce the shipped PPO configuration (configs/zoo/ppo.yml)."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
ZOO_FILE = ROOT / "configs" / "zoo" / "ppo.yml"
ENV_ID = "hev_env/PowerSplitHEV-v0"
# hev train's own keys, which zoo has no use for (its run length is n_timesteps)
HEV_ONLY = {"total_timesteps", "eval_cycles", "validation_cycles", "eval_freq", "checkpoint_freq"}


def test_zoo_file_is_the_shipped_configuration():
    shipped = yaml.safe_load((ROOT / "agents" / "hyperparams.yml").read_text())["ppo"]
    zoo = yaml.safe_load(ZOO_FILE.read_text())[ENV_ID]
    assert zoo.pop("n_timesteps") == shipped["total_timesteps"]
    assert zoo == {k: v for k, v in shipped.items() if k not in HEV_ONLY}


def test_rl_zoo3_trains_on_it(tmp_path):
    pytest.importorskip("rl_zoo3")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", ENV_ID, "--gym-packages", "hev_env",
           "--conf-file", str(ZOO_FILE), "-n", "256", "--eval-freq", "-1", "--log-folder", str(tmp_path),
           "--seed", "0", "-params", "n_steps:128", "batch_size:64", "n_epochs:1"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Loading hyperparameters from: " + str(ZOO_FILE) in done.stdout
    assert "log_std_init" in done.stdout and "regen_reserve" in done.stdout  # the file's, not zoo's defaults
    assert list(tmp_path.rglob("*.zip")), "zoo saved no model"
