"""Training stable-baselines3 agents on the environment (needs the ``rl`` extra:
stable-baselines3 and torch).

A run folder holds everything to reproduce, resume and use it, and nothing that loading has to
unpickle:

    config.yaml          the resolved hyperparameters and environment arguments
    protocol.yaml        the cycles by role: training, validation (choose best/), test (eval_cycles,
                         only reported), and whether each test cycle is held out from training
                         (``hev_agents.protocol``)
    pretrain.yaml, demonstrations.npz
                         with ``pretrain: dp``: the DP demonstrations cloned before RL, and the fit
    command.txt          the command lines that ran in it (appended by --resume)
    policy.json, weights.npz   the final policy (``hev_agents.policy``: data only)
    checkpoint/          the same for the last checkpoint, with what resuming needs: parameters.pt
                         (network and optimiser state, torch.save of tensors, read back with
                         weights_only=True), normalization.npz (the observation and reward
                         statistics) and state.json (step counts, the run's wall time over all its
                         sessions); written atomically every
                         checkpoint_freq steps, on Ctrl-C or SIGTERM and at the end
    eval.csv             the deterministic policy on the held-out and validation cycles every
                         eval_freq steps and at the end (also in tb/, which --resume appends to)
    best/                with ``validation_cycles``: the policy that did best on them so far
                         (fewest cycles failed - terminated or not charge-sustaining - then the least
                         mean SOC-corrected fuel), and selected.yaml saying when and how well
    .lock                held while a run trains in the folder: a second run there is refused

Hyperparameters come from the shipped ``hyperparams.yml`` (a section per algorithm); a
``--config`` file of the same layout is merged over them key by key, so a file that sets only
``env_kwargs: {vehicle: prius_2010}`` keeps every other setting.
"""

from __future__ import annotations

import copy
import csv
import fcntl
import inspect
import json
import os
import shutil
import signal
import sys
import time
import warnings
from contextlib import contextmanager
from importlib import resources
from pathlib import Path
from typing import Any, Callable, Mapping

import gymnasium as gym
import numpy as np
import yaml

import hev_env
from hev_env.errors import ConfigError, did_you_mean
from hev_env.files import write_atomic, write_text_atomic
from hev_env.yaml_files import load_yaml, read_yaml_file

from .learned import ALGOS
from .policy import TRAINING_ONLY_ENV_KWARGS, export_policy, trained_for, with_whole_law
from .pretrain import DEFAULTS as PRETRAIN_DEFAULTS, settings as pretrain_settings
from .protocol import not_held_out, protocol

try:
    import stable_baselines3 as sb3
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import CSVOutputFormat, Logger, TensorBoardOutputFormat
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.utils import get_device
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecMonitor, VecNormalize

    from .sb3_vec_env import BatchedVecEnv
except ModuleNotFoundError as exc:
    raise ConfigError(f"training needs stable-baselines3 and torch ({exc.name} is not installed): in the repository, "
                      "pip install torch==2.13.0 -e '.[rl]' (or pip install stable-baselines3 torch)") from None

ALGO_CLASSES = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}
RUN_KEYS = {"policy", "normalize", "n_envs", "vec_env", "total_timesteps", "env_kwargs", "eval_cycles",
            "validation_cycles", "eval_freq", "checkpoint_freq", "pretrain", *PRETRAIN_DEFAULTS}
VEC_ENVS = ("batched", "subproc")  # n_envs vehicles in one process and one compiled call, or a process each
CHARGE_SUSTAINING_SOC = 0.02  # |final - initial SOC| of a charge-sustaining run (the selection's own band; the benchmark reports SAE J1711's energy criterion)
SCHEDULED = ("learning_rate", "clip_range")


# --- hyperparameters ---------------------------------------------------------------------------
def _merge(base: dict, over: Mapping) -> dict:
    """``over`` merged into a copy of ``base``, mapping by mapping (lists and values replace)."""
    merged = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def _read_sections(path, text: str) -> dict:
    raw = load_yaml(text, str(path)) or {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: expected a mapping of algorithm sections (ppo:, sac:, td3:), got {type(raw).__name__}")
    return raw


def check_hyperparams(algo: str, params: dict, source: str) -> None:
    """Every key a known run setting or an argument of the algorithm's constructor."""
    known = set(inspect.signature(ALGO_CLASSES[algo].__init__).parameters) - {"self", "env", "policy", "seed"}
    for key in params:
        if key not in RUN_KEYS and key not in known and key not in ("algo", "seed"):
            raise ConfigError(f"{source}: {algo}.{key} is not a setting of {algo.upper()}{did_you_mean(key, known | RUN_KEYS)} "
                              f"(run settings: {', '.join(sorted(RUN_KEYS))})")
    for key in ("total_timesteps", "n_envs"):
        value = params.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
            raise ConfigError(f"{source}: {key} = {value!r} is not allowed: expected a whole number >= 1")
    try:
        pretrain_settings({"algo": algo, **params})
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    if params.get("vec_env", "batched") not in VEC_ENVS:
        raise ConfigError(f"{source}: vec_env = {params['vec_env']!r} is not allowed: expected one of {', '.join(VEC_ENVS)}")
    env_kwargs = params.get("env_kwargs", {})
    if not isinstance(env_kwargs, dict):
        raise ConfigError(f"{source}: env_kwargs must be a mapping of environment arguments")
    from hev_env.envs import PowerSplitHEVEnv

    env_args = set(inspect.signature(PowerSplitHEVEnv.__init__).parameters) - {"self"}
    for key in env_kwargs:
        if key not in env_args:
            raise ConfigError(f"{source}: env_kwargs.{key} is not an argument of the environment"
                              f"{did_you_mean(key, env_args)} (allowed: {', '.join(sorted(env_args))})")


def check_environment(params: dict) -> None:
    """Build the run's environment once here, and read its evaluation cycles: an unknown vehicle
    or cycle (``--vehicle``, ``--cycle``, ``env_kwargs``) is one ConfigError before the run starts,
    not a traceback from each worker process."""
    from hev_env.envs import PowerSplitHEVEnv

    PowerSplitHEVEnv(**(params.get("env_kwargs") or {})).close()
    for key in ("eval_cycles", "validation_cycles"):
        for name in params.get(key) or []:
            try:
                hev_env.load_cycle(name)
            except ConfigError as exc:
                raise ConfigError(f"{key}: {exc}") from None


def load_hyperparams(algo: str, config: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> dict:
    """The shipped section of ``algo``, the ``config`` file's section merged over it, then
    ``overrides`` (None values ignored)."""
    if algo not in ALGOS:
        raise ConfigError(f"unknown algorithm {algo!r}; allowed: {', '.join(ALGOS)}")
    shipped = _read_sections("hyperparams.yml", resources.files("hev_agents").joinpath("hyperparams.yml").read_text())
    params = copy.deepcopy(shipped[algo])
    source = "hyperparams.yml"
    if config:
        path = Path(config)
        if not path.is_file():
            raise ConfigError(f"{config}: no such configuration file")
        raw = _read_sections(config, path.read_text())
        if algo not in raw:
            raise ConfigError(f"{config}: no {algo!r} section; it has {', '.join(map(str, raw)) or 'none'}")
        if not isinstance(raw[algo], dict):
            raise ConfigError(f"{config}: the {algo!r} section must be a mapping of settings")
        params, source = _merge(params, raw[algo]), str(config)
    params = _merge(params, {k: v for k, v in (overrides or {}).items() if v is not None})
    check_hyperparams(algo, params, source)
    return params


def _schedule(key: str, value):
    """rl-baselines3-zoo's ``lin_<value>``: a value falling linearly to zero over the run."""
    if not (isinstance(value, str) and value.startswith("lin_")):
        return value
    try:
        start = float(value[4:])
    except ValueError:
        start = float("nan")
    if key not in SCHEDULED or not (np.isfinite(start) and start > 0):
        raise ConfigError(f"{key}: {value!r} is not allowed: 'lin_<positive number>' works for {', '.join(SCHEDULED)}")
    return LinearSchedule(start)


class LinearSchedule:
    """``start * progress_remaining`` (1 at the start of a run, 0 at its end)."""

    def __init__(self, start: float):
        self.start = start

    def __call__(self, progress_remaining: float) -> float:
        return self.start * progress_remaining


# --- environments ------------------------------------------------------------------------------
def _make_env_fn(env_kwargs, seed, rank):
    def make():
        import hev_env  # noqa: F401  (registers the id in a subprocess)

        env = Monitor(gym.make("hev_env/PowerSplitHEV-v0", **env_kwargs))
        env.reset(seed=seed + rank)
        return env

    return make


def _vec_env(params, seed):
    n = int(params.get("n_envs", 1))
    if params.get("vec_env", "batched") == "batched":
        venv = VecMonitor(BatchedVecEnv.make(n, **params.get("env_kwargs", {})))
        venv.seed(seed)  # vehicle i: seed + i, as the subprocess envs
        return venv
    fns = [_make_env_fn(params.get("env_kwargs", {}), seed, i) for i in range(n)]
    return SubprocVecEnv(fns) if n > 1 else DummyVecEnv(fns)


def evaluate(model, normalizer, cycles, env_kwargs=None) -> dict:
    """SOC-corrected mpg of the deterministic policy on each cycle (observations normalised with
    the training statistics, frozen), every cycle a vehicle of one batch (one policy call a step)."""
    from hev_env.envs import run_episodes

    def policy(obs):
        action, _ = model.predict(normalizer.normalize_obs(obs) if normalizer is not None else obs, deterministic=True)
        return action

    kwargs = {k: v for k, v in (env_kwargs or {}).items() if k not in TRAINING_ONLY_ENV_KWARGS}
    drives = run_episodes(policy, cycles, seed=0, **kwargs) if cycles else []
    return {cycle: {"soc_corrected_mpg": m["soc_corrected_mpg"], "delta_soc": m["soc_final"] - m["soc_initial"],
                    "soc_corrected_l_per_100km": m["soc_corrected_l_per_100km"], "terminated": m["terminated"]}
            for cycle, m in zip(cycles, drives)}


def evaluated_steps(run: Path) -> list[int]:
    """The steps at which a run's ``eval.csv`` (its first column) has evaluations, in order."""
    with open(Path(run) / "eval.csv", newline="") as f:
        return sorted({int(row[0]) for row in list(csv.reader(f))[1:] if row and row[0].isdigit()})


def _check_cycles(params: dict) -> tuple[list, list]:
    """(eval_cycles, validation_cycles) of a run, refused if they overlap."""
    eval_cycles = list(params.get("eval_cycles", []))
    validation = list(params.get("validation_cycles", []))
    if set(validation) & set(eval_cycles):
        raise ConfigError(f"validation_cycles {sorted(set(validation) & set(eval_cycles))} are also eval_cycles: the "
                          "held-out cycles are only reported, so a policy chosen on them would be tested on its own choice")
    return eval_cycles, validation


def selection_score(results: dict) -> tuple[int, float]:
    """How a run's policies are ranked on the validation cycles, best first: fewest cycles failed
    (terminated, or not charge-sustaining), then the least mean SOC-corrected fuel."""
    failed = sum(r["terminated"] or not abs(r["delta_soc"]) <= CHARGE_SUSTAINING_SOC for r in results.values())
    fuel = float(np.mean([r["soc_corrected_l_per_100km"] for r in results.values()]))
    return failed, fuel if np.isfinite(fuel) else float("inf")


# --- checkpoints: data only ------------------------------------------------------------------------
def _normalizer(model):
    env = model.get_env()
    return env if isinstance(env, VecNormalize) else None


def _policy_meta(params: dict) -> dict:
    kwargs = params.get("env_kwargs", {}) or {}
    vehicle, control_dt_s = trained_for(kwargs)
    return {"vehicle": vehicle, "control_dt_s": control_dt_s, "dt_s": kwargs.get("dt_s"),
            "env_kwargs": {k: v for k, v in kwargs.items() if k not in TRAINING_ONLY_ENV_KWARGS},
            "hev_env_version": hev_env.__version__}


def save_checkpoint(model, params: dict, out: Path, folder: str = "checkpoint") -> None:
    """The policy (safe format) and what resuming needs, each file written atomically."""
    target = out / folder
    normalizer = _normalizer(model)
    meta = {**_policy_meta(params), "timesteps": int(model.num_timesteps)}
    export_policy(model, params["algo"], target, normalizer, meta)
    variables = {name: _get(model, name) for name in model._get_torch_save_params()[1]}
    write_atomic(target / "parameters.pt", lambda tmp: torch.save({"modules": model.get_parameters(),
                                                                   "variables": variables}, tmp), suffix=".pt")
    if normalizer is not None:
        stats = {"obs_mean": normalizer.obs_rms.mean, "obs_var": normalizer.obs_rms.var,
                 "obs_count": np.float64(normalizer.obs_rms.count), "ret_mean": normalizer.ret_rms.mean,
                 "ret_var": normalizer.ret_rms.var, "ret_count": np.float64(normalizer.ret_rms.count)}
        write_atomic(target / "normalization.npz", lambda tmp: np.savez(tmp, **stats), suffix=".npz")
    state = {"num_timesteps": int(model.num_timesteps), "n_updates": int(getattr(model, "_n_updates", 0)),
             "wall_time_s": round(_wall_time_s(model), 1)}
    write_text_atomic(target / "state.json", json.dumps(state))


def _wall_time_s(model) -> float:
    """The run's wall time so far: earlier sessions' (a resumed run's checkpoint) and this one's."""
    return getattr(model, "hev_wall_before_s", 0.0) + time.perf_counter() - getattr(model, "hev_started_at", time.perf_counter())


def _get(obj, dotted: str):
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def load_checkpoint(model, folder: Path) -> None:
    """Restore what :func:`save_checkpoint` wrote into a model built from the run's config, with
    no unpickling (torch.load with weights_only=True, numpy without pickles, JSON)."""
    try:
        saved = torch.load(folder / "parameters.pt", map_location=get_device("auto"), weights_only=True)
        model.set_parameters(saved["modules"], exact_match=True)
        for name, value in saved["variables"].items():
            _get(model, name).data.copy_(value)
        state = json.loads((folder / "state.json").read_text())
        model.num_timesteps, model._n_updates = int(state["num_timesteps"]), int(state["n_updates"])
        model.hev_wall_before_s = float(state.get("wall_time_s", 0.0))  # (runs before this record: 0)
        normalizer = _normalizer(model)
        if normalizer is not None:
            with np.load(folder / "normalization.npz", allow_pickle=False) as s:
                normalizer.obs_rms.mean, normalizer.obs_rms.var = s["obs_mean"], s["obs_var"]
                normalizer.obs_rms.count = float(s["obs_count"])
                normalizer.ret_rms.mean, normalizer.ret_rms.var = s["ret_mean"], s["ret_var"]
                normalizer.ret_rms.count = float(s["ret_count"])
    except (OSError, KeyError, ValueError, RuntimeError, EOFError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{folder}: the checkpoint cannot be read ({type(exc).__name__}: "
                          f"{str(exc).splitlines()[0][:120] if str(exc) else 'truncated or corrupted'})") from None


# --- logging ---------------------------------------------------------------------------------------
class AppendingCSVOutputFormat(CSVOutputFormat):
    """SB3's CSV log that continues an existing file (a resumed run) instead of replacing it."""

    def __init__(self, filename: str):
        path = Path(filename)
        if path.is_file() and path.stat().st_size > 0:
            self.file = open(path, "r+")
            self.keys = self.file.readline().rstrip("\n").split(",")
            self.file.seek(0, os.SEEK_END)
        else:
            self.file = open(path, "w+")
            self.keys = []
        self.separator, self.quotechar = ",", '"'


def _logger(folder: Path) -> Logger:
    folder.mkdir(parents=True, exist_ok=True)
    formats = [AppendingCSVOutputFormat(str(folder / "progress.csv"))]
    try:
        formats.append(TensorBoardOutputFormat(str(folder)))
    except ImportError:  # tensorboard is optional
        pass
    return Logger(str(folder), formats)


# --- the run -----------------------------------------------------------------------------------------
def _pretrain(model, params: dict, out: Path, progress: bool) -> None:
    """Behaviour cloning of DP demonstrations (``hev_agents.pretrain``) before the first step.
    Written: pretrain.yaml (what was collected and how well it fitted), demonstrations.npz. A stop
    (Ctrl-C, SIGTERM) is taken between demonstrations."""
    from .demonstrations import collect
    from .pretrain import clone

    chosen = pretrain_settings(params)
    kwargs = params.get("env_kwargs") or {}

    def said(i, n):  # (a line each on a terminal, in place; elsewhere only the last)
        if _STOP_REQUESTED:
            raise KeyboardInterrupt
        if progress and (sys.stderr.isatty() or i == n):
            print(f"\rpretrain: {i}/{n} DP-solved demonstrations", end="" if i < n else "\n", file=sys.stderr, flush=True)

    demos = collect(kwargs, chosen["pretrain_episodes"], int(params["seed"]), chosen["pretrain_noise"], said)
    demos.save(out / "demonstrations.npz")
    fitted = clone(model, _normalizer(model), demos, chosen["pretrain_epochs"], chosen["pretrain_learning_rate"],
                   int(params["seed"]))
    record = {"source": chosen["pretrain"], "noise_std": chosen["pretrain_noise"], **demos.summary(),
              "behaviour_cloning": fitted, "episodes_detail": demos.episodes}
    write_text_atomic(out / "pretrain.yaml", yaml.safe_dump(record, sort_keys=False))


class RunCallback(BaseCallback):
    """Checkpoints, evaluation on the held-out and validation cycles (``eval.csv``, TensorBoard),
    the validation-selected ``best/`` policy and the progress bar of one run."""

    def __init__(self, params: dict, out: Path, best: dict | None, progress: bool, on_evaluation=None):
        super().__init__()
        self.params, self.out, self.best, self.show_progress = params, out, best, progress
        self.on_evaluation = on_evaluation
        self.eval_cycles, self.validation = _check_cycles(params)
        self.bar = None
        self.next_checkpoint = self.next_eval = 0
        self.last_eval = -1

    def _on_training_start(self):
        done = self.model.num_timesteps
        self.next_checkpoint = done + self.params.get("checkpoint_freq", 20000)
        self.next_eval = done + self.params.get("eval_freq", 50000)
        if self.show_progress and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=int(self.params["total_timesteps"]), initial=done, unit="step",
                            desc=f"{self.params['algo']} training", file=sys.stderr)

    def _on_step(self):
        if _STOP_REQUESTED:
            raise KeyboardInterrupt  # (train() saves the checkpoint)
        n = self.model.num_timesteps
        if self.bar is not None:
            self.bar.update(n - self.bar.n)
        if n >= self.next_checkpoint:
            save_checkpoint(self.model, self.params, self.out)
            self.next_checkpoint += self.params.get("checkpoint_freq", 20000)
        if n >= self.next_eval:
            self.next_eval += self.params.get("eval_freq", 50000)
            self.evaluate(n)
        return True

    def evaluate(self, n):
        if not (self.eval_cycles or self.validation) or n == self.last_eval:
            return
        self.last_eval = n
        results = evaluate(self.model, _normalizer(self.model), self.eval_cycles + self.validation,
                           env_kwargs=self.params.get("env_kwargs"))
        new = not (self.out / "eval.csv").exists()
        with open(self.out / "eval.csv", "a", newline="") as f:
            writer = csv.writer(f)
            if new:
                writer.writerow(["timesteps", "cycle", "soc_corrected_mpg", "delta_soc", "terminated"])
            for cycle, r in results.items():
                writer.writerow([n, cycle, f"{r['soc_corrected_mpg']:.3f}", f"{r['delta_soc']:.4f}", r["terminated"]])
                self.logger.record(f"eval/{cycle}_soc_corrected_mpg", r["soc_corrected_mpg"])
        if self.validation:  # keep the policy that does best on the validation cycles
            failed, fuel = selection_score({c: results[c] for c in self.validation})
            best = self.best
            if best is None or (failed, fuel) < (best["failed"], best["soc_corrected_l_per_100km"]):
                self.best = {"timesteps": int(n), "failed": int(failed), "soc_corrected_l_per_100km": fuel,
                             "validation_cycles": self.validation}
                save_checkpoint(self.model, self.params, self.out, folder="best")
                write_text_atomic(self.out / "best" / "selected.yaml", yaml.safe_dump(self.best, sort_keys=False))
            if self.on_evaluation is not None:  # (with a checkpoint of the state it heard about)
                save_checkpoint(self.model, self.params, self.out)
                self.on_evaluation(int(n), int(failed), float(fuel))

    def _on_training_end(self):
        if self.bar is not None:
            self.bar.close()


@contextmanager
def _locked(out: Path):
    """Hold ``out/.lock`` for the run: a second run in the same folder is refused, and the lock
    goes with the process however it ends."""
    out.mkdir(parents=True, exist_ok=True)
    handle = open(out / ".lock", "a+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.close()
        raise ConfigError(f"{out}: another hev train is running in this folder; wait for it or choose another --out") from None
    try:
        yield
    finally:
        fcntl.flock(handle, fcntl.LOCK_UN)
        handle.close()


_STOP_REQUESTED: list = []  # a SIGTERM or Ctrl-C came: the run stops at its next step


@contextmanager
def _stop_requests():
    """SIGTERM (a scheduler stopping the job) and Ctrl-C end the run like an interrupt, with a
    checkpoint, at the next training step: raised there, not wherever the signal lands (inside the
    compiled batch's argument unboxing it would surface as a TypeError). A second Ctrl-C interrupts
    at once."""
    def request(signum, frame):
        if _STOP_REQUESTED and signum == signal.SIGINT:
            raise KeyboardInterrupt
        _STOP_REQUESTED.append(signum)

    _STOP_REQUESTED.clear()
    try:
        previous = {sig: signal.signal(sig, request) for sig in (signal.SIGTERM, signal.SIGINT)}
    except ValueError:  # not the main thread (a Ray Tune trial): leave signals alone
        yield
        return
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        _STOP_REQUESTED.clear()


def _run_params(algo, out: Path, config, overrides: dict, seed, resume: bool) -> dict:
    """The run's parameters: a new run's (written to config.yaml) or the resumed run's."""
    if resume:
        if not (out / "config.yaml").is_file() or not (out / "checkpoint" / "parameters.pt").is_file():
            raise ConfigError(f"{out}: nothing to resume (no config.yaml and checkpoint/parameters.pt)")
        params = read_yaml_file(out / "config.yaml", "run configuration")
        if not isinstance(params, dict) or params.get("algo") not in ALGOS:
            raise ConfigError(f"{out / 'config.yaml'}: not the configuration of a run (no algo)")
        changed = [f"--{k}" for k, v in (("n-envs", overrides.get("n_envs")),
                                          ("vehicle, --cycle or --action-mode", overrides.get("env_kwargs")),
                                          ("pretrain", overrides.get("pretrain"))) if v]
        if changed:
            raise ConfigError(f"--resume continues {out} as configured: {', '.join(changed)} cannot change it "
                              "(start a new --out instead)")
        if overrides.get("total_timesteps"):
            params["total_timesteps"] = int(overrides["total_timesteps"])
        if overrides.get("vec_env"):  # how the vehicles run, not what the run is
            params["vec_env"] = overrides["vec_env"]
        check_hyperparams(params["algo"], params, str(out / "config.yaml"))
        return params
    if (out / "checkpoint" / "parameters.pt").exists() or (out / "policy.json").exists():
        raise ConfigError(f"{out}: a run is already there; use --resume to continue it or choose another --out")
    params = load_hyperparams(algo, config, overrides)
    params["algo"], params["seed"] = algo, seed
    _check_cycles(params)
    check_environment(params)
    kwargs = params.get("env_kwargs") or {}
    if kwargs.get("action_mode") == "equivalence_residual":  # its law, whole, in config.yaml (checked above)
        vehicle = hev_env.load_vehicle(kwargs.get("vehicle", hev_env.DEFAULT_VEHICLE), kwargs.get("overrides"))
        params["env_kwargs"] = with_whole_law(kwargs, vehicle.name)
    record = protocol(params)
    write_text_atomic(out / "config.yaml", yaml.safe_dump(params, sort_keys=False))
    write_text_atomic(out / "protocol.yaml", yaml.safe_dump(record, sort_keys=False))
    seen = not_held_out(record)
    if seen:
        warnings.warn(f"test cycle(s) {', '.join(seen)} are not held out: {record['test_held_out'][seen[0]]['why_not']} "
                      f"(recorded in {out / 'protocol.yaml'})")
    return params


def _model(params: dict, out: Path, resume: bool):
    """The algorithm's model on its (normalised) vector env: new, or restored from the checkpoint."""
    cls = ALGO_CLASSES[params["algo"]]
    hyper = {k: _schedule(k, v) for k, v in params.items() if k not in RUN_KEYS | {"algo", "seed"}}
    venv = _vec_env(params, params["seed"])
    if params.get("normalize"):
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=params.get("gamma", 0.99))
    try:
        model = cls(params.get("policy", "MlpPolicy"), venv, seed=params["seed"], verbose=0, **hyper)
    except (TypeError, ValueError) as exc:
        venv.close()
        raise ConfigError(f"{params['algo']}: the hyperparameters are not accepted: {exc}") from None
    if resume:
        load_checkpoint(model, out / "checkpoint")
    model.set_logger(_logger(out / "tb"))
    return model, venv


def train(algo: str, out: str | Path, config: str | Path | None = None, timesteps: int | None = None,
          n_envs: int | None = None, seed: int = 0, resume: bool = False, command: str = "",
          progress: bool = True, env_overrides: Mapping[str, Any] | None = None, vec_env: str | None = None,
          hyper_overrides: Mapping[str, Any] | None = None,
          on_evaluation: Callable[[int, int, float], None] | None = None) -> Path:
    """Train (or resume) a run in the folder ``out``; returns the folder (see the module docstring).

    ``env_overrides`` (e.g. ``{"vehicle": "prius_2010"}``) are merged into the config's ``env_kwargs``;
    ``vec_env`` ("batched", the default, or "subproc") overrides the config's; ``hyper_overrides``
    (settings, and ``env_kwargs`` as a mapping) are merged over the config (a new run only);
    ``on_evaluation(timesteps, failed, l_per_100km)`` hears each validation (hev sweep reports it)."""
    out = Path(out)
    for name, value in (("timesteps", timesteps), ("n_envs", n_envs)):
        if value is not None and value < 1:
            raise ConfigError(f"--{name.replace('_', '-')} = {value} is not allowed: expected a whole number >= 1")
    overrides = {"total_timesteps": timesteps, "n_envs": n_envs, "vec_env": vec_env}
    if hyper_overrides:
        overrides = _merge(dict(hyper_overrides), {k: v for k, v in overrides.items() if v is not None})
    if env_overrides:
        overrides["env_kwargs"] = {**overrides.get("env_kwargs", {}), **env_overrides}
    created = not out.exists()
    with _locked(out), _stop_requests():
        try:
            params = _run_params(algo, out, config, overrides, seed, resume)
        except ConfigError:
            if created:  # a refused run leaves nothing behind (the folder held only its lock)
                shutil.rmtree(out, ignore_errors=True)
            raise
        with open(out / "command.txt", "a") as f:
            f.write((command or " ".join(sys.argv)) + "\n")
        started = time.perf_counter()
        model, venv = _model(params, out, resume)
        model.hev_started_at = started  # (the wall time recorded in checkpoint/state.json)
        best_file = out / "best" / "selected.yaml"
        best = read_yaml_file(best_file) if (resume and best_file.exists()) else None
        if best is not None and not (isinstance(best, dict) and {"failed", "soc_corrected_l_per_100km"} <= set(best)):
            raise ConfigError(f"{best_file}: not a selection record (failed, soc_corrected_l_per_100km)")
        remaining = max(int(params["total_timesteps"]) - model.num_timesteps, 0)
        callback = RunCallback(params, out, best, progress, on_evaluation)
        pretraining = not resume and bool(params.get("pretrain"))
        try:
            if pretraining:
                _pretrain(model, params, out, progress)
                pretraining = False
                callback.init_callback(model)
                callback.evaluate(0)  # the clone itself, which the validation may choose
                save_checkpoint(model, params, out)
            if remaining > 0:  # (learning resets the envs, which moves the normalisation statistics)
                model.learn(total_timesteps=remaining, callback=callback, reset_num_timesteps=False)
            callback.init_callback(model)
            callback.evaluate(model.num_timesteps)  # every run ends with an evaluation
            if _STOP_REQUESTED:  # (a stop asked for during the last evaluation)
                raise KeyboardInterrupt
        except KeyboardInterrupt:
            if pretraining:  # nothing learnt: a checkpoint now would let --resume skip the cloning
                print(f"interrupted while pretraining; nothing saved: run the same command again to start {out} "
                      "afresh", file=sys.stderr)
                raise
            save_checkpoint(model, params, out)
            print(f"interrupted at {model.num_timesteps} steps; checkpoint saved in {out / 'checkpoint'}", file=sys.stderr)
            raise
        finally:
            venv.close()
            model.logger.close()  # the CSV and TensorBoard writers hold their files open
        save_checkpoint(model, params, out)
        export_policy(model, params["algo"], out, _normalizer(model),
                      {**_policy_meta(params), "timesteps": int(model.num_timesteps)})
    return out
