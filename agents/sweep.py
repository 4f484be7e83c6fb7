"""``hev sweep CONFIG``: seeds x hyperparameters x action designs x vehicles as a Ray Tune experiment.

Every trial is an ordinary ``hev train`` run folder (``OUT/tune/<trial>/run/``) with its own
validation-selected ``best/`` policy. Tune samples the configurations (a grid, random samples, or
Optuna's TPE through ``OptunaSearch``, each configuration repeated once per seed), stops bad trials
early on the validation score (ASHA, optional) and runs them on a local Ray instance or a cluster
(``--address``, ``RAY_ADDRESS``). At the end (and after ``--resume``):

* ``OUT/results.csv``: a row per trial (its values, seed, status, steps, validation score, error);
* ``OUT/results.md``: a row per configuration with the mean and the spread (min-max) over seeds;
* ``OUT/best_policy/``: the best trial's selected policy, in the project's data-only format.

The sweep file (YAML, read as data)::

    sweep:
      algo: ppo                         # ppo, sac or td3
      config: configs/ppo_shipped.yml   # the training configuration the space is laid over
      seeds: [0, 1, 2]
      search: grid                      # grid, random or optuna
      num_samples: 8                    # random and optuna: configurations drawn
      timesteps: 200000                 # per trial (default: the configuration's)
      cpus_per_trial: 1
      early_stopping: {grace_period: 2, reduction_factor: 2}   # ASHA, in evaluations; omit for none
      space:
        learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
        env_kwargs.action_min_power_w: {grid: [0, 10000]}
        env_kwargs.vehicle: {choice: [escape_hybrid_2005, prius_2010]}

A key of ``space`` is a setting of the algorithm or of the run (``n_steps``, ``gamma``, ...) or an
environment argument (``env_kwargs.NAME``); each maps to one domain: ``grid`` (every value, in
every search), ``choice`` (one drawn), ``uniform``, ``loguniform`` (two bounds) or ``randint``
(low inclusive, high exclusive). Every key and value is checked before any trial starts.

The score Tune ranks by is the run's selection rule as one number, lower better: the mean
SOC-corrected L/100 km on the validation cycles plus ``FAILED_PENALTY_L_PER_100KM`` per validation
cycle failed (terminated, or not charge-sustaining), so fewer failures always rank first.
"""

from __future__ import annotations

import csv
import io
import math
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hev_env.errors import ConfigError
from hev_env.files import write_text_atomic
from hev_env.yaml_files import read_yaml_file

from .distributed import connect, share_cores

SEARCHES = ("grid", "random", "optuna")
DOMAINS = {"grid": "a list of values", "choice": "a list of values", "uniform": "[low, high]",
           "loguniform": "[low, high], both > 0", "randint": "[low, high), whole numbers"}
SWEEP_KEYS = ("algo", "config", "seeds", "search", "num_samples", "timesteps", "cpus_per_trial", "early_stopping",
              "space")
FAILED_PENALTY_L_PER_100KM = 100.0  # per validation cycle failed: more than any car's fuel
EXPERIMENT = "tune"  # OUT/tune: Tune's experiment folder


@dataclass
class Sweep:
    algo: str
    config: str | None
    seeds: list[int]
    search: str
    num_samples: int
    timesteps: int | None
    cpus_per_trial: float
    asha: dict | None
    space: dict[str, tuple[str, list]] = field(default_factory=dict)
    source: str = "sweep"

    @property
    def keys(self) -> list[str]:
        return list(self.space)


def _whole(value, name: str, source: str, least: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise ConfigError(f"{source}: {name} = {value!r} is not allowed: expected a whole number >= {least}")
    return value


def nested(values: dict[str, Any]) -> dict:
    """Dotted space keys as the nested overrides of a training configuration."""
    out: dict = {}
    for key, value in values.items():
        head, _, rest = key.partition(".")
        if rest:
            out.setdefault(head, {})[rest] = value
        else:
            out[key] = value
    return out


def load_sweep(path: str | Path) -> Sweep:
    """The sweep file, every key and value checked (one ConfigError naming the file and key)."""
    from .training import ALGOS

    source = str(path)
    raw = read_yaml_file(path, "sweep file")
    if not isinstance(raw, dict) or not isinstance(raw.get("sweep"), dict):
        raise ConfigError(f"{source}: expected a mapping with a 'sweep:' section")
    s = raw["sweep"]
    unknown = set(s) - set(SWEEP_KEYS)
    if unknown:
        raise ConfigError(f"{source}: sweep.{sorted(unknown)[0]} is not a sweep setting; allowed: {', '.join(SWEEP_KEYS)}")
    algo = s.get("algo", "ppo")
    if algo not in ALGOS:
        raise ConfigError(f"{source}: sweep.algo = {algo!r} is not allowed: expected one of {', '.join(ALGOS)}")
    config = s.get("config")
    if config is not None:
        config = Path(config)
        if not config.is_absolute():  # relative to the sweep file, then to the working folder
            beside = Path(path).parent / config
            config = beside if beside.is_file() else config
        if not config.is_file():
            raise ConfigError(f"{source}: sweep.config = {s['config']!r}: no such training configuration file")
        config = str(config.resolve())
    seeds = s.get("seeds", [0])
    if not isinstance(seeds, list) or not seeds or len(set(map(str, seeds))) != len(seeds):
        raise ConfigError(f"{source}: sweep.seeds = {seeds!r} is not allowed: expected a list of different whole numbers")
    seeds = [_whole(x, "sweep.seeds", source, least=0) for x in seeds]
    search = s.get("search", "grid")
    if search not in SEARCHES:
        raise ConfigError(f"{source}: sweep.search = {search!r} is not allowed: expected one of {', '.join(SEARCHES)}")
    num_samples = _whole(s.get("num_samples", 1), "sweep.num_samples", source)
    timesteps = s.get("timesteps")
    timesteps = None if timesteps is None else _whole(timesteps, "sweep.timesteps", source)
    cpus = s.get("cpus_per_trial", 1)
    if isinstance(cpus, bool) or not isinstance(cpus, (int, float)) or not 0 < cpus <= 256:
        raise ConfigError(f"{source}: sweep.cpus_per_trial = {cpus!r} is not allowed: expected a number of CPUs > 0")
    asha = s.get("early_stopping")
    if asha is not None:
        if not isinstance(asha, dict) or set(asha) - {"grace_period", "reduction_factor"}:
            raise ConfigError(f"{source}: sweep.early_stopping = {asha!r} is not allowed: expected a mapping of "
                              "grace_period and reduction_factor (ASHA, in evaluations)")
        asha = {"grace_period": _whole(asha.get("grace_period", 1), "early_stopping.grace_period", source),
                "reduction_factor": _whole(asha.get("reduction_factor", 2), "early_stopping.reduction_factor", source,
                                           least=2)}
    space_raw = s.get("space") or {}
    if not isinstance(space_raw, dict):
        raise ConfigError(f"{source}: sweep.space must be a mapping of settings to domains")
    space = {}
    for key, domain in space_raw.items():
        space[str(key)] = _domain(key, domain, source)
    if search == "grid" and any(kind not in ("grid", "choice") for kind, _ in space.values()):
        raise ConfigError(f"{source}: search grid takes grid or choice domains only; use random or optuna for ranges")
    sweep = Sweep(algo, config, seeds, search, num_samples, timesteps, float(cpus), asha, space, source)
    check_sweep(sweep)
    return sweep


def _domain(key, domain, source) -> tuple[str, list]:
    where = f"{source}: sweep.space.{key}"
    if not (isinstance(domain, dict) and len(domain) == 1 and next(iter(domain)) in DOMAINS):
        raise ConfigError(f"{where} = {str(domain)[:60]} is not allowed: expected one of "
                          + "; ".join(f"{{{k}: {v}}}" for k, v in DOMAINS.items()))
    kind, values = next(iter(domain.items()))
    if not isinstance(values, list) or not values:
        raise ConfigError(f"{where}: {kind} takes {DOMAINS[kind]}")
    if kind in ("uniform", "loguniform", "randint"):
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values)
        if len(values) != 2 or not numbers or not values[0] < values[1] or (kind == "loguniform" and values[0] <= 0) \
                or (kind == "randint" and not all(isinstance(v, int) for v in values)):
            raise ConfigError(f"{where} = {{{kind}: {values}}} is not allowed: expected {DOMAINS[kind]}")
    return kind, values


def _candidates(sweep: Sweep) -> list[dict]:
    """Values to check: each value of a list, both bounds of a range, over every key (one at a time,
    plus one combination of every key's first value)."""
    firsts = {k: v[0] for k, (_, v) in sweep.space.items()}
    out = [dict(firsts)]
    for key, (kind, values) in sweep.space.items():
        for value in (values if kind in ("grid", "choice") else [values[0], values[1] - (kind == "randint")]):
            out.append({**firsts, key: value})
    return out


def check_sweep(sweep: Sweep) -> None:
    """Every space key a known setting or environment argument, every value accepted by the
    training configuration and the environment: before any trial starts."""
    from .training import check_environment, load_hyperparams

    for values in _candidates(sweep):
        overrides = nested(values)
        if sweep.timesteps:
            overrides["total_timesteps"] = sweep.timesteps
        try:
            params = load_hyperparams(sweep.algo, sweep.config, overrides)
            check_environment(params)
        except ConfigError as exc:
            shown = ", ".join(f"{k} = {v!r}" for k, v in values.items())
            raise ConfigError(f"{sweep.source}: sweep.space ({shown}): {exc}") from None
        if not params.get("validation_cycles"):
            raise ConfigError(f"{sweep.source}: the training configuration has no validation_cycles: a sweep ranks its "
                              "trials on them")


# --- Tune ----------------------------------------------------------------------------------------
def _param_space(sweep: Sweep) -> dict:
    from ray import tune

    domain = {"grid": tune.grid_search, "choice": tune.choice, "uniform": lambda v: tune.uniform(*v),
              "loguniform": lambda v: tune.loguniform(*v), "randint": lambda v: tune.randint(*v)}
    space = {}
    for key, (kind, values) in sweep.space.items():
        if sweep.search == "optuna" and kind == "grid":  # a searcher draws: a grid becomes a choice
            kind = "choice"
        elif sweep.search == "grid":  # every value of a list
            kind = "grid"
        space[key] = domain[kind](values)
    param_space: dict = {"space": space}
    if sweep.search != "optuna":  # optuna: the Repeater runs each configuration once per seed
        param_space["seed"] = tune.grid_search(sweep.seeds)
    return param_space


def score(failed: int, l_per_100km: float) -> float:
    return failed * FAILED_PENALTY_L_PER_100KM + l_per_100km


RESUMABLE = ("config.yaml", "command.txt", "eval.csv", "checkpoint", "best")  # what train(resume=True) reads


def _stage(run: Path, folder: Path) -> Path:
    """A copy of what resuming the run needs (its checkpoint is the state just reported)."""
    for name in RESUMABLE:
        source = run / name
        if source.is_dir():
            shutil.copytree(source, folder / name)
        elif source.is_file():
            shutil.copy2(source, folder / name)
    return folder


def _trial(config: dict, sweep: Sweep) -> None:
    """One trial: an ordinary hev train run in the trial's folder, reporting each validation to
    Tune with the run's checkpoint, so that a restored sweep continues each run where it was."""
    import tempfile

    from ray import tune

    from .training import train

    share_cores(int(max(1, sweep.cpus_per_trial)))
    seed = config["seed"] if "seed" in config else sweep.seeds[int(config.get("__trial_index__", 0)) % len(sweep.seeds)]
    out = Path(tune.get_context().get_trial_dir()) / "run"
    restored = tune.get_checkpoint()
    if restored is not None:  # a restored sweep: the run as it was at its last report
        with restored.as_directory() as folder:
            shutil.rmtree(out, ignore_errors=True)
            shutil.copytree(folder, out)
    resume = (out / "checkpoint" / "parameters.pt").is_file()

    def report(timesteps: int, failed: int, l_per_100km: float) -> None:
        metrics = {"score": score(failed, l_per_100km), "validation_failed": failed,
                   "validation_l_per_100km": l_per_100km, "timesteps": timesteps, "seed": seed}
        with tempfile.TemporaryDirectory() as tmp:
            tune.report(metrics, checkpoint=tune.Checkpoint.from_directory(str(_stage(out, Path(tmp)))))

    overrides = None if resume else nested(config["space"])
    train(sweep.algo, out, config=sweep.config, timesteps=None if resume else sweep.timesteps, seed=seed,
          resume=resume, progress=False, hyper_overrides=overrides, on_evaluation=report,
          command=f"hev sweep {sweep.source} (seed {seed}, {config['space']})")


def _evaluations(sweep: Sweep) -> int:
    from .training import load_hyperparams

    params = load_hyperparams(sweep.algo, sweep.config, {"total_timesteps": sweep.timesteps})
    return int(math.ceil(params["total_timesteps"] / params.get("eval_freq", 50000))) + 1


def _tuner(sweep: Sweep, out: Path, resume: bool):
    from ray import tune

    trainable = tune.with_resources(tune.with_parameters(_trial, sweep=sweep), {"cpu": sweep.cpus_per_trial})
    path = out.resolve() / EXPERIMENT  # (Tune takes absolute paths only)
    if resume:
        if not tune.Tuner.can_restore(str(path)):
            raise ConfigError(f"{out}: no sweep to resume ({path} holds no Tune experiment)")
        return tune.Tuner.restore(str(path), trainable=trainable, resume_unfinished=True, resume_errored=False)
    if path.exists():
        raise ConfigError(f"{out}: a sweep is already there; use --resume to continue it or choose another --out")
    scheduler = search_alg = None
    if sweep.asha:
        from ray.tune.schedulers import ASHAScheduler

        scheduler = ASHAScheduler(time_attr="training_iteration", max_t=_evaluations(sweep), **sweep.asha)
    samples = sweep.num_samples if sweep.search != "grid" else 1
    if sweep.search == "optuna":
        from ray.tune.search import Repeater
        from ray.tune.search.optuna import OptunaSearch

        search_alg = Repeater(OptunaSearch(seed=sweep.seeds[0]), repeat=len(sweep.seeds))
        samples = sweep.num_samples * len(sweep.seeds)
    tune_config = tune.TuneConfig(metric="score", mode="min", scheduler=scheduler, search_alg=search_alg,
                                  num_samples=samples)
    run_config = tune.RunConfig(name=EXPERIMENT, storage_path=str(out.resolve()), verbose=0,
                                failure_config=tune.FailureConfig(max_failures=0),
                                checkpoint_config=tune.CheckpointConfig(num_to_keep=1))
    return tune.Tuner(trainable, param_space=_param_space(sweep), tune_config=tune_config, run_config=run_config)


# --- results ----------------------------------------------------------------------------------------
def _selected(run: Path) -> dict | None:
    selected = run / "best" / "selected.yaml"
    if not selected.is_file():
        return None
    record = read_yaml_file(selected, "selection record")
    return record if isinstance(record, dict) and {"failed", "soc_corrected_l_per_100km"} <= set(record) else None


def trial_rows(results, sweep: Sweep) -> list[dict]:
    """A row per trial: its values, seed, status, steps and its selected policy's validation score."""
    # Tune's saved word on each trial: one still PENDING or RUNNING there was interrupted (a run short
    # of its steps, finished by Tune without an error, was stopped early by the scheduler)
    from ray.tune import ExperimentAnalysis

    try:
        tune_status = {Path(t.path).name: t.status for t in ExperimentAnalysis(results.experiment_path).trials}
    except (OSError, ValueError):
        tune_status = {}
    rows = []
    for result in results:
        folder = Path(result.path)
        config = result.config or {}
        metrics = result.metrics or {}
        run = folder / "run"
        selected = _selected(run)
        total = None
        if (run / "config.yaml").is_file():
            params = read_yaml_file(run / "config.yaml", "run configuration")
            total = params.get("total_timesteps") if isinstance(params, dict) else None
        steps = metrics.get("timesteps")
        if result.error is not None:
            status = "error"
        elif tune_status.get(folder.name) in ("PENDING", "RUNNING", "PAUSED"):
            status = "interrupted"
        elif total is not None and (steps is None or steps < total):
            status = "stopped early"
        else:
            status = "finished"
        row = {"trial": folder.name, **{k: config.get("space", {}).get(k) for k in sweep.keys},
               "seed": metrics.get("seed", config.get("seed")), "status": status, "timesteps": steps,
               "validation_failed": selected["failed"] if selected else None,
               "validation_l_per_100km": selected["soc_corrected_l_per_100km"] if selected else None,
               "score": score(selected["failed"], selected["soc_corrected_l_per_100km"]) if selected else None,
               "error": "" if result.error is None else str(result.error).strip().splitlines()[-1][:300]}
        rows.append(row)
    return sorted(rows, key=lambda r: (r["score"] is None, r["score"] if r["score"] is not None else 0.0, r["trial"]))


def configuration_rows(rows: list[dict], keys: list[str]) -> list[dict]:
    """Trials grouped by their values: seeds, the mean and the min-max of the validation score."""
    groups: dict = {}
    for row in rows:
        groups.setdefault(tuple(repr(row[k]) for k in keys), []).append(row)
    out = []
    for group in groups.values():
        scored = [r for r in group if r["validation_l_per_100km"] is not None]
        fuel = [r["validation_l_per_100km"] for r in scored]
        failed = [r["validation_failed"] for r in scored]
        out.append({**{k: group[0][k] for k in keys}, "trials": len(group), "with a policy": len(scored),
                    "errors": sum(r["status"] == "error" for r in group),
                    "stopped early": sum(r["status"] == "stopped early" for r in group),
                    "validation_failed_mean": float(np.mean(failed)) if failed else None,
                    "l_per_100km_mean": float(np.mean(fuel)) if fuel else None,
                    "l_per_100km_min": min(fuel) if fuel else None, "l_per_100km_max": max(fuel) if fuel else None,
                    "score_mean": float(np.mean([r["score"] for r in scored])) if scored else None})
    return sorted(out, key=lambda r: (r["score_mean"] is None, r["score_mean"] or 0.0))


def _csv(rows: list[dict]) -> str:
    buffer = io.StringIO()
    if rows:
        writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return buffer.getvalue()


def _markdown(configs: list[dict], keys: list[str], sweep: Sweep) -> str:
    def cell(v, digits=".3f"):
        return "-" if v is None else f"{v:{digits}}" if isinstance(v, float) else str(v)

    lines = [f"# Sweep {sweep.source}: {sweep.algo}, {sweep.search} search, seeds {sweep.seeds}", "",
             "Validation score of each trial's selected policy (SOC-corrected L/100 km on the validation cycles, "
             f"mean over seeds and min-max; a failed validation cycle adds {FAILED_PENALTY_L_PER_100KM:g}).", ""]
    header = keys + ["trials", "with a policy", "errors", "stopped early", "failed (mean)", "L/100 km mean",
                     "L/100 km min-max"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for c in configs:
        spread = "-" if c["l_per_100km_min"] is None else f"{c['l_per_100km_min']:.3f}-{c['l_per_100km_max']:.3f}"
        lines.append("| " + " | ".join([cell(c[k], ".4g") for k in keys] + [cell(c["trials"]), cell(c["with a policy"]),
                                                                       cell(c["errors"]), cell(c["stopped early"]),
                                                                       cell(c["validation_failed_mean"]),
                                                                       cell(c["l_per_100km_mean"]), spread]) + " |")
    return "\n".join(lines) + "\n"


def _export_best(rows: list[dict], results, out: Path) -> dict | None:
    """Copy the best trial's selected policy (data-only files) to ``out/best_policy``."""
    best = next((r for r in rows if r["score"] is not None), None)
    if best is None:
        return None
    source = next(Path(r.path) for r in results if Path(r.path).name == best["trial"]) / "run" / "best"
    target = out / "best_policy"
    staging = out / ".best_policy.tmp"
    shutil.rmtree(staging, ignore_errors=True)
    shutil.copytree(source, staging, ignore=shutil.ignore_patterns("parameters.pt", "*.pkl"))
    write_text_atomic(staging / "trial.txt", f"{best['trial']}\n")
    shutil.rmtree(target, ignore_errors=True)
    staging.rename(target)  # whole or not at all
    return best


def run_sweep(sweep: Sweep, out: str | Path, address: str | None = None, resume: bool = False) -> dict:
    """Run (or resume) the sweep into ``out``; returns {"trials", "configurations", "best"}."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("RAY_AIR_NEW_OUTPUT", "0")  # Tune's own tables off (verbose=0): the CLI reports
    connect(address)
    tuner = _tuner(sweep, out, resume)
    results = tuner.fit()
    rows = trial_rows(results, sweep)
    configs = configuration_rows(rows, sweep.keys)
    write_text_atomic(out / "results.csv", _csv(rows))
    write_text_atomic(out / "results.md", _markdown(configs, sweep.keys, sweep))
    best = _export_best(rows, results, out)
    return {"trials": rows, "configurations": configs, "best": best}


def grid_size(sweep: Sweep) -> int:
    """Trials a grid sweep runs (configurations x seeds)."""
    sizes = [len(v) for kind, v in sweep.space.values()]
    return int(np.prod(sizes or [1])) * len(sweep.seeds)

