"""Trained policies as supervisory controllers for ``simulate()``, ``hev simulate`` and the benchmark.

A policy folder in the project's format (``policy.json`` + ``weights.npz``, see
``hev_agents.policy``) is read as data and run in numpy: loading it can never run code, and it
needs neither torch nor stable-baselines3. The controller builds the environment's observation
from the same inputs (``observation.from_inputs``), normalised with the training statistics, and
maps the action as the environment does (``ActionMap``). It refuses to drive a vehicle or to
act at a control step the policy was not trained for.

A folder holding only stable-baselines3's ``model.zip`` (older runs, other tools) is refused:
unpickling that file can run arbitrary code. With ``trust_policy=True`` (``--trust-policy``) it
is loaded through stable-baselines3 after a warning; ``hev export-policy`` converts it.
"""

from __future__ import annotations

import json
import warnings
from importlib import resources
from pathlib import Path

import numpy as np

from hev_env.control import SupervisoryCommand, SupervisoryController, SupervisoryInput
from hev_env.errors import ConfigError
from hev_env.yaml_files import read_yaml_file

from .policy import POLICY_FILE, load_policy, trained_for

SHIPPED_POLICY = "policies/ppo_escape_hybrid_2005"  # the Escape's; each vehicle's is policies/ppo_<vehicle>
ALGOS = ("ppo", "sac", "td3")


_CHECKPOINT_NOTICES: set[str] = set()  # run folders already announced as driven from their checkpoint


def find_policy(path: str | Path) -> Path:
    """The policy folder of ``path`` (a folder, or its ``policy.json``): itself, or for a run
    stopped before its end its last checkpoint, said once per folder with a UserWarning. Raises
    ConfigError naming what was looked for."""
    path = Path(path)
    if path.is_file():
        if path.name != POLICY_FILE:
            raise ConfigError(f"{path}: not a policy: give the run folder or its {POLICY_FILE}")
        path = path.parent
    if not path.exists():
        raise ConfigError(f"{path}: no such policy folder")
    final, checkpoint = path / POLICY_FILE, path / "checkpoint" / POLICY_FILE
    # a finished run that was resumed and then interrupted has a newer checkpoint than its final policy
    if final.is_file() and not (checkpoint.is_file() and _steps(checkpoint.parent) > _steps(path)):
        return path
    if checkpoint.is_file():
        key = str(path.resolve())
        if key not in _CHECKPOINT_NOTICES:  # a benchmark builds each controller more than once
            _CHECKPOINT_NOTICES.add(key)
            why = "newer than its final policy (the run was resumed)" if final.is_file() else \
                "no final policy (the run did not finish)"
            warnings.warn(f"{path}: {why}; using its last checkpoint, {path / 'checkpoint'} "
                          f"({_timesteps(path / 'checkpoint')})", stacklevel=3)
        return path / "checkpoint"
    raise ConfigError(f"{path}: no trained policy: looked for {path / POLICY_FILE} (a finished run) and "
                      f"{path / 'checkpoint' / POLICY_FILE} (an interrupted one); neither is there")


def _steps(folder: Path) -> int:
    """The training steps a policy folder's policy.json records (-1: unknown)."""
    try:
        return int(json.loads((folder / POLICY_FILE).read_text())["timesteps"])
    except (OSError, ValueError, KeyError, TypeError):
        return -1


def _timesteps(folder: Path) -> str:
    steps = _steps(folder)
    return f"{steps} steps" if steps >= 0 else "steps unknown"


class LearnedController(SupervisoryController):
    """A trained policy of the project's format (see the module docstring)."""

    def __init__(self, path: str | Path, algo: str | None = None):
        from hev_env.envs import observation as OBS

        folder = find_policy(path)
        self.policy = load_policy(folder)
        if algo is not None and self.policy.algo != algo:
            raise ConfigError(f"{folder}: a {self.policy.algo} policy, asked for as {algo}")
        # the policy's inputs by name (a policy without names was trained on the first ones, in this order)
        names = self.policy.meta.get("observation_names") or list(OBS.NAMES[: self.policy.meta["observation_size"]])
        unknown = [n for n in names if n not in OBS.NAMES]
        if unknown or len(names) != self.policy.meta["observation_size"]:
            raise ConfigError(f"{folder}: the policy was trained on observations this hev_env does not give "
                              f"({', '.join(unknown) or len(names)}; it gives {', '.join(OBS.NAMES)}): retrain it "
                              "with hev train")
        self._inputs = np.array([OBS.NAMES.index(n) for n in names])
        self.name = f"{self.policy.algo}:{path}"
        self._design(self.policy.meta.get("env_kwargs") or {}, self.policy.source)

    def _design(self, env_kwargs: dict, source) -> None:
        """The action design a policy was trained with, from its environment arguments."""
        from hev_env.control.supervisory import CANDIDATE_POWER_LEVELS
        from hev_env.envs.actions import CHOOSER_MODES, check_power_levels

        self._min_power_w = float(env_kwargs.get("action_min_power_w", env_kwargs.get("engine_min_power_w", 0.0)))
        self._mode = str(env_kwargs.get("action_mode", "engine_power"))
        self._law = env_kwargs.get("equivalence_law")  # equivalence_residual's base (training records it)
        self._lag_s = env_kwargs.get("factor_time_constant_s", 0.0)
        # a chooser design's candidate set (a policy that records none trained on the default, 24)
        self._levels = CANDIDATE_POWER_LEVELS
        if self._mode in CHOOSER_MODES and "power_levels" in env_kwargs:
            try:
                self._levels = check_power_levels(env_kwargs["power_levels"])
            except ConfigError as exc:
                raise ConfigError(f"{source}: {exc}") from None
        if self._lag_s and self._mode not in CHOOSER_MODES:
            raise ConfigError(f"{source}: factor_time_constant_s is recorded with action_mode {self._mode!r}, "
                              "which does not take it")

    @property
    def design_kwargs(self) -> dict:
        """The environment arguments of the policy's action design (what ``hev export-policy``
        records), the residual design's law whole."""
        from hev_env.envs.actions import CHOOSER_MODES

        out = {"action_mode": self._mode, "action_min_power_w": self._min_power_w}
        if self._law is not None:
            out["equivalence_law"] = self._law
        if self._lag_s:
            out["factor_time_constant_s"] = self._lag_s
        if self._mode in CHOOSER_MODES:
            out["power_levels"] = self._levels
        return out

    def reset(self, vehicle, cycle, control_dt_s: float) -> None:
        from gymnasium import spaces

        meta = self.policy.meta
        trained_on = meta.get("vehicle")
        if trained_on is not None and trained_on != vehicle.name:
            raise ConfigError(f"{self.policy.source}: the policy was trained on {trained_on} and cannot drive {vehicle.name}: "
                              f"train one for it (hev train --vehicle {vehicle.name})")
        dt = meta.get("control_dt_s")
        if dt is not None and abs(float(dt) - control_dt_s) > 1e-9:
            raise ConfigError(f"{self.policy.source}: the policy acts every {dt:g} s and this run every {control_dt_s:g} s")
        space = self.policy.action_space
        gym_space = (spaces.Discrete(space["n"]) if space["type"] == "discrete"
                     else spaces.Box(np.float32(space["low"]), np.float32(space["high"])))
        self._cycle = cycle
        self._actions = _action_map(vehicle, gym_space, self._min_power_w, self._mode, self._levels)
        self._chooser = None
        if self._actions.chooses:  # the policy sets the factor, ECMS's minimisation the point
            from hev_env.control.equivalence_law import shipped_law
            from hev_env.envs.actions import FactorChooser, check_time_constant

            law = None
            if self._mode == "equivalence_residual":
                recorded = self._law
                if recorded is None:  # (every hev train, rllib and export-policy run records it)
                    warnings.warn(f"{self.name}: the policy records no equivalence_law; it drives by the shipped "
                                  f"ECMS law of {vehicle.name}, which may not be the one it was trained on", stacklevel=2)
                try:  # a recorded law is whole: a term added since takes its default (the law before it)
                    law = shipped_law(vehicle.name, recorded)
                except ConfigError as exc:
                    raise ConfigError(f"{self.policy.source}: {exc}") from None
            try:
                lag_s = check_time_constant(self._lag_s, self._actions)
            except ConfigError as exc:
                raise ConfigError(f"{self.policy.source}: {exc}") from None
            self._chooser = FactorChooser(self._actions, vehicle, control_dt_s, law, lag_s)

    def act(self, s: SupervisoryInput) -> SupervisoryCommand:
        from hev_env.envs.observation import from_inputs

        action = self.policy.act(from_inputs(s, self._cycle)[self._inputs])
        if self._chooser is not None:
            return self._chooser.choose(s, action)
        return SupervisoryCommand(*self._actions.command(action, s.demand_power_w))


def _action_map(vehicle, space, min_power_w: float, mode: str, power_levels: int):
    from hev_env.control.operating_line import operating_line
    from hev_env.envs.actions import ActionMap

    return ActionMap.for_space(space, operating_line(vehicle.engine).max_power_w,
                               vehicle.generator_brake.capacity_nm > 0, min_power_w, mode, power_levels)


class TrustedSB3Controller(LearnedController):
    """A stable-baselines3 ``model.zip`` (and ``vecnormalize.pkl``) loaded by unpickling: only
    for files the user trusts."""

    def __init__(self, path: str | Path, algo: str = "ppo"):
        path = Path(path)
        model_path = path / "model.zip" if path.is_dir() else path
        if not model_path.is_file():
            raise ConfigError(f"{model_path}: no such policy file")
        warnings.warn(f"{model_path}: loading a stable-baselines3 zip unpickles it, which runs any code inside it; "
                      "do this only with files you trust (hev export-policy converts them to the safe format)",
                      stacklevel=2)
        self.policy = _TrustedSB3Policy(model_path, algo)
        self.name = f"{algo}:{path}"
        self._design(self.policy.env_kwargs, model_path)


class _TrustedSB3Policy:
    def __init__(self, model_path: Path, algo: str):
        import pickle

        from hev_env.envs import observation as OBS

        try:
            import stable_baselines3 as sb3
        except ModuleNotFoundError as exc:
            raise ConfigError(f"loading {model_path} needs stable-baselines3 and torch ({exc.name} is not installed)") from None

        # the training schedules are not needed to act, and may name modules that no longer exist
        schedules = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0, "clip_range": lambda _: 0.0}
        algo_class = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[algo]
        self.model = algo_class.load(str(model_path), device="cpu", custom_objects=schedules)
        self.algo, self.source = algo, str(model_path)
        shape = tuple(self.model.observation_space.shape or ())
        if shape != (OBS.SIZE,):
            raise ConfigError(f"{model_path}: the policy was trained on {shape[0] if shape else 'no'} observations and "
                              f"this hev_env gives {OBS.SIZE}: retrain it with hev train")
        configs = [p / "config.yaml" for p in (model_path.parent, model_path.parent.parent) if (p / "config.yaml").exists()]
        config = (read_yaml_file(configs[0]) or {}) if configs else {}
        if not isinstance(config, dict):
            raise ConfigError(f"{configs[0]}: not a run configuration (expected a mapping)")
        self.env_kwargs = config.get("env_kwargs", {}) or {}
        norm_path = model_path.parent / "vecnormalize.pkl"
        self.normalizer = None
        if norm_path.exists():
            with open(norm_path, "rb") as f:
                self.normalizer = pickle.load(f)
        elif config.get("normalize"):
            raise ConfigError(f"{model_path}: the policy was trained with normalised observations and "
                              f"{norm_path.name} is missing beside it")
        # what the run trained for, recorded as its own policies record it (unknown without a run configuration)
        vehicle, control_dt_s = trained_for(self.env_kwargs) if configs else (None, None)
        self.meta = {"vehicle": vehicle, "control_dt_s": control_dt_s}
        space = self.model.action_space
        self.action_space = ({"type": "discrete", "n": int(space.n)} if hasattr(space, "n") else
                             {"type": "box", "low": space.low.tolist(), "high": space.high.tolist()})

    def act(self, obs):
        if self.normalizer is not None:
            n = self.normalizer
            obs = np.clip((obs - n.obs_rms.mean) / np.sqrt(n.obs_rms.var + n.epsilon), -n.clip_obs, n.clip_obs)
        action, _ = self.model.predict(np.asarray(obs, dtype=np.float32)[None, :], deterministic=True)
        return action[0]


def shipped_vehicles() -> list[str]:
    """The vehicles a PPO policy is shipped for."""
    root = resources.files("hev_agents").joinpath("policies")
    return sorted(p.name.removeprefix("ppo_") for p in root.iterdir()
                  if p.name.startswith("ppo_") and p.joinpath(POLICY_FILE).is_file())


def shipped_policy_folder(vehicle: str = "escape_hybrid_2005") -> Path:
    """The shipped PPO policy of ``vehicle``; ConfigError naming the vehicles that have one."""
    folder = resources.files("hev_agents").joinpath("policies", f"ppo_{vehicle}")
    if not folder.joinpath(POLICY_FILE).is_file():
        raise ConfigError(f"no shipped PPO policy for {vehicle} (shipped for: {', '.join(shipped_vehicles()) or 'none'}); "
                          f"train one with hev train --algo ppo --vehicle {vehicle} and use --controller ppo:PATH")
    return Path(str(folder))


class ShippedPolicy(SupervisoryController):
    """``ppo``: the shipped policy of the vehicle a run drives (``policies/ppo_<vehicle>``), which
    refuses, as every trained policy does, a control step it was not trained for."""

    name = "ppo"

    def __init__(self):
        self._policy: LearnedController | None = None

    def reset(self, vehicle, cycle, control_dt_s: float) -> None:
        folder = shipped_policy_folder(vehicle.name)
        if self._policy is None or Path(self._policy.policy.source) != folder:
            self._policy = LearnedController(folder, "ppo")
        self._policy.reset(vehicle, cycle, control_dt_s)

    def act(self, s: SupervisoryInput) -> SupervisoryCommand:
        return self._policy.act(s)


def _controller(algo: str, path: str | None, trust_policy: bool) -> SupervisoryController:
    if path is None:
        if algo != "ppo":
            raise ConfigError(f"no {algo.upper()} policy is shipped: give a trained run as {algo}:PATH")
        return ShippedPolicy()
    folder = Path(path)
    has_safe = (folder / POLICY_FILE).is_file() or (folder / "checkpoint" / POLICY_FILE).is_file()
    legacy = folder / "model.zip" if folder.is_dir() else folder
    if not has_safe and legacy.suffix == ".zip" and legacy.is_file():
        if not trust_policy:
            raise ConfigError(f"{legacy}: a stable-baselines3 zip, which can run code when loaded; convert it with "
                              f"hev export-policy --trust-policy {path}, or pass --trust-policy if you trust it")
        return TrustedSB3Controller(folder, algo)
    return LearnedController(folder, algo)


# The controller entry points (pyproject.toml): "ppo" is the shipped policy, "ALGO:PATH" a trained run.
def ppo(path: str | None = None, trust_policy: bool = False) -> SupervisoryController:
    return _controller("ppo", path, trust_policy)


def sac(path: str | None = None, trust_policy: bool = False) -> LearnedController:
    return _controller("sac", path, trust_policy)


def td3(path: str | None = None, trust_policy: bool = False) -> LearnedController:
    return _controller("td3", path, trust_policy)
