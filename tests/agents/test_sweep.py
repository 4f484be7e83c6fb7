"""hev sweep on a local Ray instance: trials as hev train runs, the table, the best policy, restore,
and bad sweep files refused before any trial starts."""

import csv

import pytest

pytest.importorskip("stable_baselines3")
ray = pytest.importorskip("ray")
pytest.importorskip("ray.tune")

from hev_agents.cli import main  # noqa: E402
from hev_agents.sweep import load_sweep, run_sweep  # noqa: E402
from hev_env.errors import ConfigError  # noqa: E402

TRAINING = """ppo:
  n_steps: 64
  batch_size: 64
  n_epochs: 1
  n_envs: 1
  total_timesteps: 256
  eval_freq: 128
  checkpoint_freq: 128
  env_kwargs: {cycle: synthetic}
  eval_cycles: []
  validation_cycles: [stop_and_go]
"""


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    yield
    ray.shutdown()


def sweep_file(tmp_path, body: str):
    (tmp_path / "train.yml").write_text(TRAINING)
    path = tmp_path / "sweep.yml"
    path.write_text("sweep:\n  algo: ppo\n  config: train.yml\n" + body)
    return path


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_a_grid_sweep_records_every_trial_exports_the_best_and_restores(tmp_path, local_ray):
    # n_steps 1 passes the file's checks but PPO refuses it when the trial builds its model: a
    # failed trial is recorded and the sweep goes on
    path = sweep_file(tmp_path, "  seeds: [0, 1]\n  search: grid\n  space:\n    n_steps: {grid: [64, 1]}\n")
    out = tmp_path / "out"
    summary = run_sweep(load_sweep(path), out)
    rows = read_rows(out / "results.csv")
    assert len(rows) == 4 and sorted(r["seed"] for r in rows) == ["0", "0", "1", "1"]
    good = [r for r in rows if r["n_steps"] == "64"]
    bad = [r for r in rows if r["n_steps"] == "1"]
    assert all(r["status"] == "finished" and r["timesteps"] == "256" for r in good)
    assert all(r["status"] == "error" and r["error"] for r in bad)
    for r in good:  # each trial an ordinary run folder, with its validation-selected policy
        run = out / "runs" / r["trial"]
        assert f"seed{r['seed']}_n_steps=64" in r["trial"] and not set(r["trial"]) & set(", ")  # --controllers ppo:RUN
        assert (run / "config.yaml").is_file() and (run / "best" / "selected.yaml").is_file()
        assert float(r["validation_l_per_100km"]) > 0
    table = (out / "results.md").read_text()
    assert "| 64 | 2 | 2 | 0 | 0 |" in table and "| 1 | 2 | 0 | 2 | 0 |" in table  # trials, with a policy, errors
    assert (out / "best_policy" / "policy.json").is_file() and (out / "best_policy" / "weights.npz").is_file()
    assert summary["best"]["trial"] == min(good, key=lambda r: float(r["score"]))["trial"]
    assert not list((out / "best_policy").glob("*.pt"))  # data only

    assert (out / "sweep.yml").read_text() == path.read_text()  # pinned
    again = run_sweep(load_sweep(path), out, resume=True)  # Tune's restore: nothing left to run
    assert [(r["trial"], r["status"]) for r in again["trials"]] == [(r["trial"], r["status"]) for r in summary["trials"]]
    with pytest.raises(ConfigError, match="a sweep is already there; use --resume"):
        run_sweep(load_sweep(path), out)
    path.write_text(path.read_text().replace("seeds: [0, 1]", "seeds: [0, 1, 2]"))
    with pytest.raises(ConfigError, match="differs from the file the sweep in .* started with"):
        run_sweep(load_sweep(path), out, resume=True)


@pytest.mark.parametrize("search", ["optuna", "random"])
def test_drawn_configurations_are_the_same_for_every_seed(tmp_path, local_ray, search):
    extra = "" if search == "optuna" else "  early_stopping: {grace_period: 1, reduction_factor: 2}\n"
    path = sweep_file(tmp_path, f"  seeds: [3, 4]\n  search: {search}\n  num_samples: 1\n{extra}"
                                "  space:\n    learning_rate: {loguniform: [1.0e-4, 1.0e-3]}\n")
    summary = run_sweep(load_sweep(path), tmp_path / "out")
    trials = summary["trials"]
    assert sorted(t["seed"] for t in trials) == [3, 4]
    assert len({t["learning_rate"] for t in trials}) == 1 and 1e-4 <= trials[0]["learning_rate"] <= 1e-3
    assert all(t["status"] in ("finished", "stopped early") for t in trials)
    assert summary["configurations"][0]["trials"] == 2 and summary["configurations"][0]["with a policy"] == 2


@pytest.mark.parametrize("body, words", [
    ("  space:\n    learning_rat: {grid: [0.001]}\n", "learning_rat is not a setting of PPO; did you mean 'learning_rate'"),
    ("  space:\n    env_kwargs.vehicel: {grid: [prius_2010]}\n", "env_kwargs.vehicel is not an argument of the environment"),
    ("  space:\n    env_kwargs.vehicle: {grid: [no_such_car]}\n", "no_such_car"),
    ("  space:\n    gamma: {uniform: [0.9, 0.99]}\n", "search grid takes grid or choice domains only"),
    ("  search: random\n  space:\n    gamma: {uniform: [0.99, 0.9]}\n", "expected [low, high]"),
    ("  space:\n    gamma: 0.9\n", "sweep.space.gamma = 0.9 is not allowed"),
    ("  seeds: [1, 1]\n", "expected a list of different whole numbers"),
    ("  searches: grid\n", "sweep.searches is not a sweep setting"),
    ("  space:\n    seed: {grid: [1, 2]}\n", "sweep.space.seed is not allowed"),
    ("  space:\n    gamma.x: {grid: [1]}\n", "sweep.space.gamma.x is not allowed"),
    ("  space:\n    learning_rate: {grid: [lin_x]}\n", "learning_rate: 'lin_x' is not allowed"),
    ("  search: optuna\n  early_stopping: {grace_period: 1}\n  space:\n    gamma: {uniform: [0.9, 0.99]}\n",
     "early_stopping does not go with search optuna"),
    ("  early_stopping: {grace_period: 9}\n", "early_stopping.grace_period = 9 is more than the 3 validations"),
    ("  space:\n    env_kwargs.cycle: {grid: [stop_and_go]}\n",
     "validation cycle 'stop_and_go' overlaps the training cycle 'stop_and_go'"),
])
def test_bad_sweep_files_are_refused_in_one_line_before_ray_starts(tmp_path, capsys, body, words):
    path = sweep_file(tmp_path, body)
    with pytest.raises(ConfigError, match=None) as caught:
        load_sweep(path)
    assert words in str(caught.value)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_the_shipped_sweep_file_is_valid():
    from pathlib import Path

    from hev_agents.sweep import grid_size

    sweep = load_sweep(Path(__file__).resolve().parents[2] / "configs" / "sweep_ppo.yml")
    assert grid_size(sweep) == 12 and sweep.seeds == [0, 1, 2] and sweep.asha
