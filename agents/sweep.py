"""``hev sweep CONFIG``: seeds x hyperparameters x action designs x vehicles as a Ray Tune experiment.

Every trial is an ordinary ``hev train`` run folder (``OUT/runs/<trial>/``) with its own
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
      config: ppo_shipped.yml           # the training configuration (relative to this file, or the folder)
      seeds: [0, 1, 2]
      search: random                    # grid (grid and choice domains only), random or optuna
      num_samples: 4                    # random: draws per grid combination; optuna: configurations
      timesteps: 200000                 # per trial (default: the configuration's)
      cpus_per_trial: 1
      early_stopping: {grace_period: 2, reduction_factor: 2}   # ASHA, in evaluations (not with optuna)
      space:
        learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
        env_kwargs.action_min_power_w: {grid: [0, 10000]}
        env_kwargs.vehicle: {choice: [escape_hybrid_2005, prius_2010]}

A key of ``space`` is a setting of the algorithm or of the run (``n_steps``, ``gamma``, ...) or an
environment argument (``env_kwargs.NAME``); each maps to one domain: ``grid`` (every value),
``choice`` (one value drawn per configuration; under ``search: grid`` every value, as a grid),
``uniform``, ``loguniform`` (two bounds) or ``randint`` (low inclusive, high exclusive). With
``search: random`` the grids' combinations are each crossed with ``num_samples`` draws of the
other domains, drawn here from ``seeds[0]`` so that every seed trains the same configurations;
with ``search: optuna`` a grid is a choice too and Optuna proposes ``num_samples`` configurations.
Every key and value is checked against the algorithm, the run settings and the environment
before any trial starts.

Run folders are ``OUT/runs/<trial>/``, written by the trials themselves: on a cluster ``OUT`` must
be a folder every node can write (a shared file system). A resumed sweep continues every
unfinished run from its last checkpoint in that folder.

The score Tune ranks by (and ASHA stops on, and Optuna learns from) is the run's selection rule
as one number, lower better, for the best policy so far: the mean SOC-corrected L/100 km on the
validation cycles plus ``FAILED_PENALTY_L_PER_100KM`` per validation cycle failed (terminated, or
not charge-sustaining). The tables rank by the pair itself: fewest failures, then least fuel.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
import re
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
DEFAULT_ALGO = "ppo"
NOT_SWEPT = ("seed", "algo", "env_kwargs")  # the seed is the sweep's seeds; env arguments go as env_kwargs.NAME
FAILED_PENALTY_L_PER_100KM = 100.0  # per validation cycle failed: more than any car's fuel
EXPERIMENT = "tune"  # OUT/tune: Tune's experiment folder
RUNS = "runs"  # OUT/runs/<trial>: the trials' hev train run folders
PINNED = "sweep.yml"  # OUT/sweep.yml: the sweep file as it started (a resume must not change it)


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
    text: str = ""  # the file as read (pinned in OUT)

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
    algo = s.get("algo", DEFAULT_ALGO)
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
    for key in space:
        head, dot, rest = key.partition(".")
        if key in NOT_SWEPT or (dot and (head != "env_kwargs" or not rest or "." in rest)):
            raise ConfigError(f"{source}: sweep.space.{key} is not allowed: give settings by name and environment "
                              "arguments as env_kwargs.NAME (the seed is the sweep's seeds:)")
    if asha is not None and search == "optuna":
        raise ConfigError(f"{source}: early_stopping does not go with search optuna (Optuna learns from each "
                          "configuration's mean over its seeds, which stopping some of them would skew)")
    sweep = Sweep(algo, config, seeds, search, num_samples, timesteps, float(cpus), asha, space, source,
                  Path(path).read_text())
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
    """Values to check: each value of a list, both bounds of a range (as the trials get them:
    floats for uniform and loguniform), over every key (one at a time, plus one combination of
    every key's first value)."""
    def values_of(kind, values):
        if kind in ("grid", "choice"):
            return values
        if kind == "randint":
            return [values[0], values[1] - 1]
        return [float(values[0]), float(values[1])]

    firsts = {k: values_of(kind, v)[0] for k, (kind, v) in sweep.space.items()}
    out = [dict(firsts)]
    for key, (kind, values) in sweep.space.items():
        for value in values_of(kind, values):
            out.append({**firsts, key: value})
    return out


def evaluations(params: dict) -> int:
    """Validations a run of ``params`` reports: one every eval_freq steps and one at its end."""
    return int(params["total_timesteps"] // params.get("eval_freq", 50000)) + 1


def check_sweep(sweep: Sweep) -> int:
    """Every space key a known setting or environment argument, every value accepted by the
    training configuration and the environment, before any trial starts; returns the most
    validations a trial reports."""
    from .protocol import protocol
    from .training import _check_cycles, _schedule, check_environment, load_hyperparams

    most = 0
    for values in _candidates(sweep):
        overrides = nested(values)
        if sweep.timesteps:
            overrides["total_timesteps"] = sweep.timesteps
        try:
            params = load_hyperparams(sweep.algo, sweep.config, overrides)
            for key, value in params.items():
                _schedule(key, value)  # a bad lin_ schedule
            _check_cycles(params)
            check_environment(params)
            protocol(params)  # (a validation cycle trained or tested on)
        except ConfigError as exc:
            shown = ", ".join(f"{k} = {v!r}" for k, v in values.items())
            raise ConfigError(f"{sweep.source}: sweep.space ({shown}): {exc}") from None
        if not params.get("validation_cycles"):
            raise ConfigError(f"{sweep.source}: the training configuration has no validation_cycles: a sweep ranks its "
                              "trials on them")
        most = max(most, evaluations(params))
        if sweep.asha and sweep.asha["grace_period"] > evaluations(params):
            raise ConfigError(f"{sweep.source}: early_stopping.grace_period = {sweep.asha['grace_period']} is more than "
                              f"the {evaluations(params)} validations a run of {params['total_timesteps']} steps reports "
                              f"(one per eval_freq = {params.get('eval_freq', 50000)} steps, and one at its end)")
    return most


def configurations(sweep: Sweep) -> list[dict]:
    """grid and random: every configuration the trials train (each with every seed)."""
    grids = [(k, v) for k, (kind, v) in sweep.space.items() if kind == "grid" or sweep.search == "grid"]
    drawn = [(k, kind, v) for k, (kind, v) in sweep.space.items() if not (kind == "grid" or sweep.search == "grid")]
    rng = np.random.default_rng(sweep.seeds[0])
    out = []
    for combination in itertools.product(*[v for _, v in grids]):
        for _ in range(sweep.num_samples if drawn else 1):
            values = dict(zip([k for k, _ in grids], combination))
            for key, kind, v in drawn:
                if kind == "choice":
                    values[key] = v[int(rng.integers(len(v)))]
                elif kind == "uniform":
                    values[key] = float(rng.uniform(v[0], v[1]))
                elif kind == "loguniform":
                    values[key] = float(np.exp(rng.uniform(np.log(v[0]), np.log(v[1]))))
                else:
                    values[key] = int(rng.integers(v[0], v[1]))
            out.append({k: values[k] for k in sweep.space})
    return out


# --- Tune ----------------------------------------------------------------------------------------
def _param_space(sweep: Sweep) -> dict:
    from ray import tune

    if sweep.search != "optuna":  # the configurations drawn here, each with every seed
        return {"space": tune.grid_search(configurations(sweep)), "seed": tune.grid_search(sweep.seeds)}
    domain = {"grid": tune.choice, "choice": tune.choice, "uniform": lambda v: tune.uniform(*v),
              "loguniform": lambda v: tune.loguniform(*v), "randint": lambda v: tune.randint(*v)}
    return {"space": {key: domain[kind](values) for key, (kind, values) in sweep.space.items()}}


def score(failed: int, l_per_100km: float) -> float:
    return failed * FAILED_PENALTY_L_PER_100KM + l_per_100km


def trial_seed(config: dict, sweep: Sweep) -> int:
    """A trial's seed: its own (grid, random), or its place among its configuration's repeats (optuna)."""
    if "seed" in config:
        return int(config["seed"])
    return sweep.seeds[int(config.get("__trial_index__", 0)) % len(sweep.seeds)]


def _trial(config: dict, sweep: Sweep, out: str, cwd: str) -> None:
    """One trial: an ordinary hev train run in ``OUT/runs/<trial>``, reporting each validation; a
    restored trial continues its run from the run's last checkpoint."""
    from ray import tune

    from .training import evaluated_steps, train

    os.chdir(cwd)  # Tune starts trials in a folder of its own: relative paths are the user's
    threads = int(max(1, sweep.cpus_per_trial))
    share_cores(threads)
    import torch

    torch.set_num_threads(threads)  # (torch's pool, like numba's, would take every core of the machine)
    seed = trial_seed(config, sweep)
    run = Path(out) / RUNS / Path(tune.get_context().get_trial_dir()).name
    resume = (run / "checkpoint" / "parameters.pt").is_file()
    before = _selected(run) if resume else None  # a resumed run's best so far
    best = [score(before["failed"], before["soc_corrected_l_per_100km"]) if before else math.inf]

    def report(timesteps: int, failed: int, l_per_100km: float) -> None:
        best[0] = min(best[0], score(failed, l_per_100km))  # the selected policy's, as the tables rank
        # ASHA's clock: the run's validations so far, from its eval.csv (a resumed trial's Tune
        # iterations start again at 1)
        validations = len(evaluated_steps(run))
        tune.report({"score": best[0], "validation_failed": failed, "validation_l_per_100km": l_per_100km,
                     "timesteps": timesteps, "seed": seed, "validations": validations})

    train(sweep.algo, run, config=sweep.config, timesteps=None if resume else sweep.timesteps, seed=seed,
          resume=resume, progress=False, hyper_overrides=None if resume else nested(config["space"]),
          on_evaluation=report, command=f"hev sweep {sweep.source} (seed {seed}, {config['space']})")


def trial_dirname(trial) -> str:
    """A trial's folder name: its id, its seed (grid and random searches: an optuna trial's seed
    is its place among its configuration's repeats, known only when it runs) and its values, in
    characters a path and the benchmark's comma-separated ``--controllers ppo:PATH`` both take
    (Tune's own names hold commas and spaces)."""
    values = [f"seed{trial.config['seed']}"] if "seed" in trial.config else []
    for key, value in sorted(trial.config.get("space", {}).items()):
        value = f"{value:.4g}" if isinstance(value, float) else str(value)
        values.append(f"{key.rsplit('.', 1)[-1]}={value}")
    name = "_".join([trial.trial_id, *values])
    return re.sub(r"[^A-Za-z0-9._=+-]", "-", name)[:120]


def _tuner(sweep: Sweep, out: Path, resume: bool, most_evaluations: int):
    from ray import tune

    trainable = tune.with_resources(tune.with_parameters(_trial, sweep=sweep, out=str(out), cwd=os.getcwd()),
                                    {"cpu": sweep.cpus_per_trial})
    path = out / EXPERIMENT  # (Tune takes absolute paths only)
    if resume:
        if not tune.Tuner.can_restore(str(path)):
            raise ConfigError(f"{out}: no sweep to resume ({path} holds no Tune experiment)")
        return tune.Tuner.restore(str(path), trainable=trainable, resume_unfinished=True, resume_errored=False)
    if path.exists():
        raise ConfigError(f"{out}: a sweep is already there; use --resume to continue it or choose another --out")
    scheduler = search_alg = None
    samples = 1
    if sweep.asha:
        from ray.tune.schedulers import ASHAScheduler

        # stop_last_trials=False: a run that reaches its last validation finishes and writes its policy
        scheduler = ASHAScheduler(time_attr="validations", max_t=most_evaluations + 1, stop_last_trials=False,
                                  **sweep.asha)
    if sweep.search == "optuna":
        from ray.tune.search import Repeater
        from ray.tune.search.optuna import OptunaSearch

        search_alg = Repeater(OptunaSearch(seed=sweep.seeds[0]), repeat=len(sweep.seeds))
        samples = sweep.num_samples * len(sweep.seeds)
    tune_config = tune.TuneConfig(metric="score", mode="min", scheduler=scheduler, search_alg=search_alg,
                                  num_samples=samples, trial_dirname_creator=trial_dirname)
    run_config = tune.RunConfig(name=EXPERIMENT, storage_path=str(out), verbose=0,
                                failure_config=tune.FailureConfig(max_failures=0))
    return tune.Tuner(trainable, param_space=_param_space(sweep), tune_config=tune_config, run_config=run_config)


# --- results ----------------------------------------------------------------------------------------
def _selected(run: Path) -> dict | None:
    selected = run / "best" / "selected.yaml"
    if not selected.is_file():
        return None
    record = read_yaml_file(selected, "selection record")
    return record if isinstance(record, dict) and {"failed", "soc_corrected_l_per_100km"} <= set(record) else None


def _last_line(error) -> str:
    lines = str(error).strip().splitlines()
    return lines[-1][:300] if lines else type(error).__name__


def trial_rows(results, sweep: Sweep, out: Path) -> list[dict]:
    """A row per trial: its values, seed, status, steps and its selected policy's validation score."""
    from ray.tune import ExperimentAnalysis

    # Tune's saved word on each trial: one still PENDING or RUNNING there was interrupted (a run short
    # of its steps, finished by Tune without an error, was stopped early by the scheduler)
    try:
        tune_status = {Path(t.path).name: t.status for t in ExperimentAnalysis(results.experiment_path).trials}
    except (OSError, ValueError):
        tune_status = {}
    rows = []
    for result in results:
        name = Path(result.path).name
        config = result.config or {}
        metrics = result.metrics or {}
        run = out / RUNS / name
        selected = _selected(run)
        total = None
        if (run / "config.yaml").is_file():
            params = read_yaml_file(run / "config.yaml", "run configuration")
            total = params.get("total_timesteps") if isinstance(params, dict) else None
        steps = metrics.get("timesteps")
        if result.error is not None:
            status = "error"
        elif tune_status.get(name) in ("PENDING", "RUNNING", "PAUSED"):
            status = "interrupted"
        elif total is not None and (steps is None or steps < total):
            status = "stopped early"
        else:
            status = "finished"
        failed = selected["failed"] if selected else None
        fuel = selected["soc_corrected_l_per_100km"] if selected else None
        wall = run_wall_time_s(run)
        rows.append({"trial": name, **{k: config.get("space", {}).get(k) for k in sweep.keys},
                     "seed": trial_seed(config, sweep) if config else None, "status": status, "timesteps": steps,
                     "validation_failed": failed, "validation_l_per_100km": fuel,
                     "score": score(failed, fuel) if selected else None, "wall_time_s": wall,
                     "error": "" if result.error is None else _last_line(result.error)})
    return sorted(rows, key=lambda r: (r["score"] is None, r["validation_failed"] or 0,
                                       r["validation_l_per_100km"] or 0.0, r["trial"]))


def run_wall_time_s(run: Path) -> float | None:
    """A training run's own clock over all its sessions (``checkpoint/state.json``; None for a run
    without that record)."""
    try:
        return float(json.loads((run / "checkpoint" / "state.json").read_text())["wall_time_s"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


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
                    "wall_time_s_mean": _mean([r["wall_time_s"] for r in group if r.get("wall_time_s") is not None])})
    return sorted(out, key=lambda r: (r["l_per_100km_mean"] is None, r["validation_failed_mean"] or 0.0,
                                      r["l_per_100km_mean"] or 0.0))


def _mean(values: list) -> float | None:
    return float(np.mean(values)) if values else None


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
             "mean over seeds and min-max; ranked by the mean number of validation cycles failed, then fuel).", ""]
    header = keys + ["trials", "with a policy", "errors", "stopped early", "failed (mean)", "L/100 km mean",
                     "L/100 km min-max", "wall time per trial (s, mean)"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for c in configs:
        spread = "-" if c["l_per_100km_min"] is None else f"{c['l_per_100km_min']:.3f}-{c['l_per_100km_max']:.3f}"
        lines.append("| " + " | ".join([cell(c[k], ".4g") for k in keys] + [cell(c["trials"]), cell(c["with a policy"]),
                                                                       cell(c["errors"]), cell(c["stopped early"]),
                                                                       cell(c["validation_failed_mean"]),
                                                                       cell(c["l_per_100km_mean"]), spread,
                                                                       cell(c["wall_time_s_mean"], ".0f")]) + " |")
    return "\n".join(lines) + "\n"


BEST_FILES = ("policy.json", "weights.npz", "normalization.npz", "selected.yaml")  # data only


def _export_best(rows: list[dict], out: Path) -> dict | None:
    """Copy the best trial's selected policy (its data files) to ``out/best_policy``; the old one
    is only removed once the new one is whole."""
    best = next((r for r in rows if r["score"] is not None and r["status"] != "error"), None)
    if best is None:
        return None
    source = out / RUNS / best["trial"] / "best"
    target, staging, old = out / "best_policy", out / ".best_policy.new", out / ".best_policy.old"
    for folder in (staging, old):
        shutil.rmtree(folder, ignore_errors=True)
    staging.mkdir()
    for name in BEST_FILES:
        if (source / name).is_file():
            shutil.copy2(source / name, staging / name)
    write_text_atomic(staging / "trial.txt", f"{best['trial']}\n")
    if target.exists():
        target.rename(old)
    staging.rename(target)
    shutil.rmtree(old, ignore_errors=True)
    return best


def run_sweep(sweep: Sweep, out: str | Path, address: str | None = None, resume: bool = False) -> dict:
    """Run (or resume) the sweep into ``out``; returns {"trials", "configurations", "best"}."""
    out = Path(out).resolve()
    most = check_sweep(sweep)
    pinned = out / PINNED
    if resume and pinned.is_file() and pinned.read_text() != sweep.text:
        raise ConfigError(f"{sweep.source} differs from the file the sweep in {out} started with ({pinned}): a resumed "
                          "sweep runs as it started (start a new --out for a changed one)")
    os.environ.setdefault("RAY_AIR_NEW_OUTPUT", "0")  # Tune's own tables off (verbose=0): the CLI reports
    tuner = _tuner(sweep, out, resume, most)
    out.mkdir(parents=True, exist_ok=True)
    if not resume:
        write_text_atomic(pinned, sweep.text)
    connect(address)
    results = tuner.fit()
    rows = trial_rows(results, sweep, out)
    configs = configuration_rows(rows, sweep.keys)
    write_text_atomic(out / "results.csv", _csv(rows))
    write_text_atomic(out / "results.md", _markdown(configs, sweep.keys, sweep))
    best = _export_best(rows, out)
    return {"trials": rows, "configurations": configs, "best": best}


def grid_size(sweep: Sweep) -> int:
    """Trials a grid or random sweep runs (configurations x seeds)."""
    return len(configurations(sweep)) * len(sweep.seeds)
