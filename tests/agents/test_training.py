"""Training: a few hundred PPO steps; the run folder holds data only; resume restores the step count
and the normalisation statistics exactly; a trained policy drives simulate(); bad runs are refused."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from hev_agents.cli import main  # noqa: E402
from hev_agents.training import load_hyperparams, train  # noqa: E402
from hev_env.errors import ConfigError  # noqa: E402

CONFIG = ("ppo:\n  policy: MlpPolicy\n  n_steps: 128\n  batch_size: 64\n  n_epochs: 1\n  normalize: true\n"
          "  learning_rate: lin_3.0e-4\n  n_envs: 1\n  total_timesteps: 256\n  env_kwargs: {cycle: stop_and_go}\n"
          "  eval_cycles: [stop_and_go]\n  validation_cycles: ['synthetic:1']\n  eval_freq: 128\n  checkpoint_freq: 128\n")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    config = out / "hp.yml"
    config.write_text(CONFIG)
    with pytest.warns(UserWarning, match="stop_and_go are not held out"):  # (it trains and tests on one cycle)
        train("ppo", out / "r", config=config, progress=False)
    return out / "r"


def test_run_folder_records_everything_and_nothing_to_unpickle(run):
    for name in ("config.yaml", "command.txt", "policy.json", "weights.npz", "eval.csv", "checkpoint/policy.json",
                 "checkpoint/parameters.pt", "checkpoint/normalization.npz", "checkpoint/state.json"):
        assert (run / name).exists(), name
    assert not list(run.rglob("*.pkl")) and not list(run.rglob("*.zip"))
    eval_csv = (run / "eval.csv").read_text()
    assert "soc_corrected_mpg" in eval_csv and "synthetic:1" in eval_csv
    meta = json.loads((run / "policy.json").read_text())
    assert meta["vehicle"] == "escape_hybrid_2005" and meta["control_dt_s"] == 1.0 and meta["timesteps"] == 256
    assert oct((run / "policy.json").stat().st_mode & 0o777) == oct(0o666 & ~_umask())  # follows the umask


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_the_best_policy_on_the_validation_cycles_is_kept(run):
    import yaml

    best = yaml.safe_load((run / "best" / "selected.yaml").read_text())
    assert best["timesteps"] in (128, 256) and best["validation_cycles"] == ["synthetic:1"]
    assert json.loads((run / "best" / "policy.json").read_text())["timesteps"] == best["timesteps"]


def test_a_test_cycle_that_is_trained_on_is_recorded_and_warned_of(run):
    import yaml

    record = yaml.safe_load((run / "protocol.yaml").read_text())  # the fixture trains and tests on stop_and_go
    assert record["test_held_out"]["stop_and_go"]["held_out"] is False
    assert record["validation_cycles"] == ["synthetic:1"]


def test_a_run_trained_on_udds_says_ftp75_is_not_held_out(tmp_path):
    config = tmp_path / "hp.yml"
    config.write_text("ppo:\n  n_steps: 32\n  batch_size: 32\n  n_envs: 1\n  env_kwargs: {cycle: udds}\n"
                      "  eval_cycles: [ftp75]\n  validation_cycles: []\n")
    with pytest.warns(UserWarning, match="ftp75 are not held out: its trace overlaps the training cycle.s. udds"):
        train("ppo", tmp_path / "u", config=config, timesteps=32, progress=False)


def test_validation_cycles_must_not_be_the_held_out_ones(tmp_path):
    config = tmp_path / "hp.yml"
    config.write_text("ppo:\n  n_steps: 64\n  n_envs: 1\n  total_timesteps: 64\n  env_kwargs: {cycle: stop_and_go}\n"
                      "  eval_cycles: [hwfet]\n  validation_cycles: [hwfet]\n")
    with pytest.raises(ConfigError, match="also eval_cycles"):
        train("ppo", tmp_path / "v", config=config, progress=False)


def test_a_config_file_is_merged_over_the_shipped_settings(tmp_path):
    shipped = load_hyperparams("ppo")
    config = tmp_path / "mine.yml"
    config.write_text("ppo:\n  env_kwargs: {vehicle: prius_2010}\n")
    mine = load_hyperparams("ppo", config)
    assert mine["env_kwargs"]["vehicle"] == "prius_2010"
    assert mine["env_kwargs"]["reward_weights"] == shipped["env_kwargs"]["reward_weights"]
    assert mine["validation_cycles"] == shipped["validation_cycles"] and mine["normalize"] is True


@pytest.mark.parametrize("text, words", [
    ("ppo:\n  n_step: 64\n", ["ppo.n_step", "did you mean 'n_steps'"]),
    ("ppo:\n  env_kwargs: {vehicel: prius_2010}\n", ["env_kwargs.vehicel", "did you mean 'vehicle'"]),
    ("ppo:\n  total_timesteps: 0\n", ["total_timesteps = 0"]),
    ("sac:\n  n_steps: 64\n", ["no 'ppo' section"]),
    ("ppo: [1, 2]\n", ["must be a mapping"]),
    ("ppo:\n  env_kwargs: {vehicle: prius_2011}\n", ["unknown vehicle 'prius_2011'", "prius_2010"]),
    ("ppo:\n  eval_cycles: [ftp57]\n", ["eval_cycles", "unknown cycle 'ftp57'", "ftp75"]),
])
def test_bad_hyperparameters_are_refused_before_training(tmp_path, text, words):
    config = tmp_path / "bad.yml"
    config.write_text(text)
    with pytest.raises(ConfigError) as info:
        train("ppo", tmp_path / "x", config=config, progress=False)
    assert all(w in str(info.value) for w in words), str(info.value)
    assert not (tmp_path / "x").exists()  # nothing left behind, not even the folder


def test_nested_settings_merge_key_by_key(tmp_path):
    shipped = load_hyperparams("ppo")
    config = tmp_path / "mine.yml"
    config.write_text("ppo:\n  policy_kwargs: {net_arch: [32, 32]}\n  env_kwargs: {reward_weights: {soc: 300.0}}\n")
    mine = load_hyperparams("ppo", config, {"env_kwargs": {"vehicle": "prius_2010"}})  # what --vehicle gives
    assert mine["policy_kwargs"] == {**shipped["policy_kwargs"], "net_arch": [32, 32]}  # log_std_init kept
    assert mine["env_kwargs"]["reward_weights"] == {**shipped["env_kwargs"]["reward_weights"], "soc": 300.0}
    assert mine["env_kwargs"]["vehicle"] == "prius_2010"
    assert mine["env_kwargs"]["randomize"] == shipped["env_kwargs"]["randomize"]


def test_cli_names_a_misspelt_hyperparameter_in_one_line(tmp_path, capsys):
    config = tmp_path / "my.yml"
    config.write_text("ppo:\n  n_step: 64\n")
    assert main(["train", "--config", str(config), "--out", str(tmp_path / "x"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("hev: error:"), err
    assert all(w in err[0] for w in (str(config), "ppo.n_step", "did you mean 'n_steps'"))


@pytest.mark.parametrize("option, words", [
    (["--vehicle", "prius_2011"], ["unknown vehicle 'prius_2011'", "prius_2010"]),
    (["--cycle", "ftp57"], ["unknown cycle 'ftp57'", "did you mean 'ftp75'"]),
])
def test_cli_refuses_an_unknown_vehicle_or_cycle_before_training(tmp_path, capsys, option, words):
    assert main(["train", "--out", str(tmp_path / "t"), "--quiet", *option]) == 2  # two envs: worker processes
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and all(w in err[0] for w in words), err
    assert not (tmp_path / "t").exists()


def test_cli_trains_on_a_vehicle_and_cycle_and_says_what_was_evaluated(tmp_path, capsys):
    import yaml

    config = tmp_path / "hp.yml"
    config.write_text("ppo:\n  n_steps: 64\n  batch_size: 64\n  n_epochs: 1\n  n_envs: 1\n  eval_cycles: []\n"
                      "  validation_cycles: []\n")
    out = tmp_path / "p"
    assert main(["train", "--config", str(config), "--vehicle", "prius_2010", "--cycle", "stop_and_go",
                 "--action-mode", "torque_split", "--timesteps", "64", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "eval.csv" not in printed and "no evaluation: the configuration has no eval_cycles" in printed
    params = yaml.safe_load((out / "config.yaml").read_text())
    kwargs = params["env_kwargs"]
    assert kwargs["vehicle"] == "prius_2010" and kwargs["cycle"] == "stop_and_go"
    assert kwargs["action_mode"] == "torque_split"
    protocol = yaml.safe_load((out / "protocol.yaml").read_text())
    assert protocol["training_cycles"] == ["stop_and_go"] and protocol["test_cycles"] == []
    assert kwargs["reward_weights"] == load_hyperparams("ppo")["env_kwargs"]["reward_weights"]  # the rest kept
    assert json.loads((out / "policy.json").read_text())["vehicle"] == "prius_2010"


@pytest.mark.parametrize("option", [["--timesteps", "0"], ["--timesteps", "-5"], ["--n-envs", "0"]])
def test_cli_refuses_empty_runs(tmp_path, capsys, option):
    assert main(["train", "--out", str(tmp_path / "t"), "--quiet", *option]) == 2
    assert "expected a whole number >= 1" in capsys.readouterr().err
    assert not (tmp_path / "t" / "policy.json").exists()


def test_selection_ranks_charge_sustaining_first_then_fuel():
    from hev_agents.training import selection_score

    def r(fuel, dsoc, term=False):
        return {"a": {"soc_corrected_l_per_100km": fuel, "delta_soc": dsoc, "terminated": term}}

    assert selection_score(r(5.0, 0.01)) < selection_score(r(5.1, 0.0))
    assert selection_score(r(6.0, 0.0)) < selection_score(r(4.0, 0.05))
    assert selection_score(r(6.0, 0.0)) < selection_score(r(4.0, 0.0, term=True))


def test_linear_schedules_and_their_errors():
    from hev_agents.training import _schedule

    lr = _schedule("learning_rate", "lin_3e-4")
    assert lr(1.0) == pytest.approx(3e-4) and lr(0.25) == pytest.approx(7.5e-5)
    assert _schedule("gamma", 0.99) == 0.99
    with pytest.raises(ConfigError, match="lin_<positive number>"):
        _schedule("learning_rate", "lin_fast")
    with pytest.raises(ConfigError, match="learning_rate, clip_range"):
        _schedule("gamma", "lin_0.99")


def test_a_policy_on_discrete_actions_drives_simulate(tmp_path, capsys):
    config = tmp_path / "hp.yml"
    config.write_text("ppo:\n  n_steps: 64\n  batch_size: 32\n  n_epochs: 1\n  normalize: true\n  n_envs: 1\n"
                      "  total_timesteps: 64\n  eval_cycles: []\n  validation_cycles: []\n"
                      "  env_kwargs: {cycle: stop_and_go, continuous: false, power_levels: 6}\n")
    train("ppo", tmp_path / "d", config=config, progress=False)
    assert main(["simulate", "--cycle", "stop_and_go", "--controller", f"ppo:{tmp_path / 'd'}", "--json"]) == 0
    assert '"controller": "ppo:' in capsys.readouterr().out


def test_resume_restores_step_count_and_normalisation_and_appends_the_log(run):
    def stats():
        with np.load(run / "checkpoint" / "normalization.npz", allow_pickle=False) as s:
            return {k: s[k].copy() for k in s.files}

    before, rows_before = stats(), len((run / "tb" / "progress.csv").read_text().splitlines())
    assert json.loads((run / "checkpoint" / "state.json").read_text())["num_timesteps"] == 256
    train("ppo", run, timesteps=256, resume=True, progress=False)  # nothing left to do: a no-op continuation
    again = stats()
    for key in before:
        np.testing.assert_array_equal(before[key], again[key])
    train("ppo", run, timesteps=384, resume=True, progress=False)
    assert json.loads((run / "checkpoint" / "state.json").read_text())["num_timesteps"] == 384
    assert json.loads((run / "policy.json").read_text())["timesteps"] == 384
    assert len((run / "tb" / "progress.csv").read_text().splitlines()) > rows_before  # appended, not replaced
    assert len((run / "command.txt").read_text().splitlines()) == 3


def test_a_resumed_model_gets_the_schedule_and_weights_back(run):
    from hev_agents.training import _model

    import yaml

    params = yaml.safe_load((run / "config.yaml").read_text())
    model, venv = _model(params, run, resume=True)
    try:
        assert model.num_timesteps == json.loads((run / "checkpoint" / "state.json").read_text())["num_timesteps"]
        assert model.lr_schedule(0.5) == pytest.approx(1.5e-4)  # lin_3.0e-4 comes back from config.yaml
        with np.load(run / "checkpoint" / "weights.npz", allow_pickle=False) as w:
            first = model.policy.mlp_extractor.policy_net[0].weight.detach().numpy()
            np.testing.assert_allclose(first, w["layer0_weight"], rtol=0, atol=0)
    finally:
        venv.close()


def test_trained_policy_drives_simulate(run, capsys):
    assert main(["simulate", "--cycle", "stop_and_go", "--controller", f"ppo:{run}", "--json"]) == 0
    assert '"controller": "ppo:' in capsys.readouterr().out


def test_an_interrupted_run_drives_from_its_last_checkpoint(run, tmp_path, capsys):
    import shutil

    stopped = tmp_path / "stopped"
    shutil.copytree(run, stopped)
    (stopped / "policy.json").unlink()
    with pytest.warns(UserWarning, match="last checkpoint") as said:
        assert main(["simulate", "--cycle", "stop_and_go", "--controller", f"ppo:{stopped}", "--json"]) == 0
        assert main(["simulate", "--cycle", "stop_and_go", "--controller", f"ppo:{stopped}", "--json"]) == 0
    assert len([w for w in said if "last checkpoint" in str(w.message)]) == 1  # said once
    # from the command line: one line on stderr
    other = tmp_path / "other"
    shutil.copytree(stopped, other)
    done = subprocess.run([sys.executable, "-m", "hev_agents.cli", "simulate", "--cycle", "stop_and_go", "--controller",
                           f"ppo:{other}", "--quiet"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lines = [line for line in done.stderr.splitlines() if "compiling" not in line]
    assert len(lines) == 1 and lines[0].startswith(f"hev: warning: {other}: no final policy (the run did not finish); "
                                                   f"using its last checkpoint, {other / 'checkpoint'} ("), done.stderr
    assert lines[0].endswith(" steps)"), done.stderr


def test_a_run_without_any_policy_is_one_clear_error(run, tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["simulate", "--cycle", "stop_and_go", "--controller", f"ppo:{empty}"]) == 2
    err = capsys.readouterr().err
    assert f"{empty / 'policy.json'} (a finished run) and {empty / 'checkpoint' / 'policy.json'}" in err
    assert "Traceback" not in err
    assert main(["simulate", "--cycle", "stop_and_go", "--controller", f"ppo:{run / 'policy.json'}", "--json"]) == 0


def test_refuses_to_overwrite_a_run(run):
    with pytest.raises(ConfigError, match="already there"):
        train("ppo", run, progress=False)


def test_a_second_run_in_the_same_folder_is_refused(tmp_path):
    import fcntl

    folder = tmp_path / "busy"
    folder.mkdir()
    with open(folder / ".lock", "a+") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # another run holds the folder
        with pytest.raises(ConfigError, match="another hev train is running"):
            train("ppo", folder, timesteps=64, progress=False)
    assert not (folder / "config.yaml").exists()


def test_sigterm_stops_a_run_with_a_checkpoint(tmp_path):
    config = tmp_path / "hp.yml"
    config.write_text("ppo:\n  n_steps: 64\n  batch_size: 64\n  n_epochs: 1\n  n_envs: 1\n  total_timesteps: 1000000\n"
                      "  env_kwargs: {cycle: stop_and_go}\n  eval_cycles: []\n  validation_cycles: []\n"
                      "  checkpoint_freq: 64\n")
    out = tmp_path / "term"
    proc = subprocess.Popen([sys.executable, "-m", "hev_agents.cli", "train", "--config", str(config), "--out", str(out),
                             "--quiet"], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not (out / "checkpoint" / "state.json").exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "checkpoint saved" in err
    state = json.loads((out / "checkpoint" / "state.json").read_text())
    assert state["num_timesteps"] >= 64


def test_each_shipped_policy_drives_its_vehicle_and_refuses_what_it_was_not_trained_for(capsys):
    from hev_agents.learned import shipped_policy_folder, shipped_vehicles
    from hev_env import simulate

    assert shipped_vehicles() == ["escape_hybrid_2005", "prius_2010"]
    for vehicle in shipped_vehicles():  # "ppo" is the policy of the vehicle driven
        m = simulate(vehicle, "stop_and_go", "ppo").metrics
        assert np.isfinite(m["soc_corrected_mpg"]) and m["speed_error_rms_mps"] < 0.5
        assert json.loads((shipped_policy_folder(vehicle) / "policy.json").read_text())["vehicle"] == vehicle
    escape = shipped_policy_folder("escape_hybrid_2005")
    assert main(["simulate", "--vehicle", "prius_2010", "--cycle", "stop_and_go", "--controller", f"ppo:{escape}"]) == 2
    assert "trained on escape_hybrid_2005 and cannot drive prius_2010" in capsys.readouterr().err
    assert main(["simulate", "--cycle", "stop_and_go", "--controller", "ppo", "--control-dt", "0.5"]) == 2
    assert "acts every 1 s and this run every 0.5 s" in capsys.readouterr().err
    with pytest.raises(ConfigError, match="no shipped PPO policy for my_car .shipped for: escape_hybrid_2005, prius_2010"):
        shipped_policy_folder("my_car")


def test_a_truncated_checkpoint_is_one_clear_error(run, tmp_path):
    import shutil

    broken = tmp_path / "broken"
    shutil.copytree(run, broken)
    data = (broken / "checkpoint" / "parameters.pt").read_bytes()
    (broken / "checkpoint" / "parameters.pt").write_bytes(data[: len(data) // 3])
    with pytest.raises(ConfigError, match="the checkpoint cannot be read"):
        train("ppo", broken, timesteps=512, resume=True, progress=False)


def test_resume_refuses_what_would_change_the_run(tmp_path):
    folder, config = tmp_path / "run", tmp_path / "short.yml"
    config.write_text("ppo:\n  n_steps: 32\n  batch_size: 32\n  eval_cycles: []\n  validation_cycles: []\n")
    train("ppo", folder, config=config, timesteps=64, n_envs=1, progress=False)
    for kwargs, word in (({"n_envs": 2}, "--n-envs"), ({"env_overrides": {"vehicle": "prius_2010"}}, "--vehicle"),
                         ({"env_overrides": {"action_mode": "torque_split"}}, "--action-mode")):
        with pytest.raises(ConfigError, match=f"--resume continues .* {word}"):
            train("ppo", folder, timesteps=128, resume=True, progress=False, **kwargs)


def test_a_resumed_run_interrupted_later_drives_its_newer_checkpoint(tmp_path):
    """A finished run's policy.json is older than the checkpoint a resumed, interrupted run wrote."""
    import json
    import warnings

    from hev_agents.learned import find_policy

    folder = tmp_path / "run"
    (folder / "checkpoint").mkdir(parents=True)
    (folder / "policy.json").write_text(json.dumps({"timesteps": 1000}))
    (folder / "checkpoint" / "policy.json").write_text(json.dumps({"timesteps": 3000}))
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert find_policy(folder) == folder / "checkpoint"
    assert "newer than its final policy" in str(seen[0].message)
    (folder / "checkpoint" / "policy.json").write_text(json.dumps({"timesteps": 500}))
    assert find_policy(folder) == folder
    (folder / "weights.npz").write_text("")
    with pytest.raises(ConfigError, match="weights.npz: not a policy"):
        find_policy(folder / "weights.npz")
