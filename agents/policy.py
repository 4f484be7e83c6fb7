"""Trained policies in a format that holds data only: ``policy.json`` (what the network is, its
action and observation spaces, its normalisation and where it was trained) and ``weights.npz``
(its arrays). Loading reads JSON and ``numpy.load(allow_pickle=False)``: it can never run code,
and it needs neither torch nor stable-baselines3. The deterministic action is computed in numpy
exactly as stable-baselines3's ``predict(obs, deterministic=True)`` computes it.

Writing a policy (:func:`export_policy`) needs the trained stable-baselines3 model.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hev_env.errors import ConfigError
from hev_env.files import write_atomic

FORMAT = "hev_env.policy"
VERSION = 1
POLICY_FILE, WEIGHTS_FILE = "policy.json", "weights.npz"
# environment arguments of training only: a policy drives each cycle as it is (not recorded with it)
TRAINING_ONLY_ENV_KWARGS = ("cycle", "training_cycles", "randomize", "soc_initial")
MAX_FILE_BYTES = 256 * 1024 * 1024  # a policy of this project is tens of kB; refuse what cannot be one
ACTIVATIONS = {"tanh": np.tanh, "relu": lambda z: np.maximum(z, 0.0), "identity": lambda z: z}
OUTPUTS = ("clip", "tanh_unscale", "unscale", "argmax")  # how the last layer's output becomes the action


@dataclass
class Policy:
    """A feed-forward policy network and what it needs to act: see the module docstring."""

    meta: dict
    weights: list  # (W, b) per layer
    activations: list  # per layer
    obs_mean: np.ndarray | None
    obs_var: np.ndarray | None
    source: str

    @property
    def algo(self) -> str:
        return self.meta["algo"]

    @property
    def action_space(self) -> dict:
        return self.meta["action_space"]

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_mean is None:
            return obs
        n = self.meta["normalization"]
        return np.clip((obs - self.obs_mean) / np.sqrt(self.obs_var + n["epsilon"]), -n["clip_obs"], n["clip_obs"])

    def act(self, obs: np.ndarray):
        """The deterministic action for one observation (an array, or an index when discrete)."""
        z = self.normalize(np.asarray(obs, dtype=np.float64))
        for (w, b), activation in zip(self.weights, self.activations):
            z = ACTIVATIONS[activation](w @ z + b)
        space, output = self.action_space, self.meta["output"]
        if output == "argmax":
            return int(np.argmax(z))
        low, high = np.asarray(space["low"]), np.asarray(space["high"])
        if output == "tanh_unscale":
            z = np.tanh(z)
        if output in ("tanh_unscale", "unscale"):
            z = low + 0.5 * (z + 1.0) * (high - low)
        return np.clip(z, low, high).astype(np.float32)


def trained_for(env_kwargs) -> tuple[str | None, float]:
    """The vehicle (None: a vehicle file, not a built-in name) and control step [s] a run with
    these environment arguments trained for, as its policy records them (the environment's
    defaults where the run gives none)."""
    from hev_env import DEFAULT_VEHICLE

    kwargs = env_kwargs or {}
    vehicle = kwargs.get("vehicle", DEFAULT_VEHICLE)
    try:
        control_dt_s = float(kwargs.get("control_dt_s", 1.0))
    except (TypeError, ValueError):
        raise ConfigError(f"env_kwargs.control_dt_s = {kwargs.get('control_dt_s')!r} is not allowed: expected a number of "
                          "seconds") from None
    return (vehicle if isinstance(vehicle, str) and "/" not in vehicle else None), control_dt_s


def with_whole_law(env_kwargs, vehicle_name: str) -> dict:
    """``env_kwargs`` with, for the ``equivalence_residual`` design, the whole ECMS law it drives
    by (``shipped_law``'s reading of the given terms: a whole law as it is, fewer terms over the
    vehicle's shipped law), so that a run, and the policy it saves, keep the law they trained on
    when the shipped one is re-tuned."""
    from dataclasses import asdict

    from hev_env.control.equivalence_law import shipped_law

    out = dict(env_kwargs or {})
    if out.get("action_mode") == "equivalence_residual":
        out["equivalence_law"] = asdict(shipped_law(vehicle_name, out.get("equivalence_law")))
    return out


def _fail(source, what: str) -> ConfigError:
    return ConfigError(f"{source}: {what}")


def _read_json(path: Path) -> dict:
    if path.stat().st_size > MAX_FILE_BYTES:
        raise _fail(path, f"{path.stat().st_size} bytes is not a policy description (at most {MAX_FILE_BYTES})")
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise _fail(path, f"not a policy description: {str(exc).splitlines()[0][:120]}") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise _fail(path, f"not a policy description (expected a JSON object with format {FORMAT!r})")
    if meta.get("version") != VERSION:
        raise _fail(path, f"policy format version {meta.get('version')!r}; this hev_env reads version {VERSION}")
    return meta


def _read_weights(path: Path) -> dict:
    if not path.is_file():
        raise _fail(path, "no such file: the policy's weights are missing")
    if path.stat().st_size > MAX_FILE_BYTES:
        raise _fail(path, f"{path.stat().st_size} bytes is more than a policy's weights (at most {MAX_FILE_BYTES})")
    try:
        with np.load(path, allow_pickle=False) as archive:
            return {k: np.asarray(archive[k], dtype=np.float64) for k in archive.files}
    except (ValueError, OSError, EOFError, KeyError, zipfile.BadZipFile) as exc:  # truncated, corrupted, objects
        raise _fail(path, f"cannot be read as the policy's weights ({str(exc).splitlines()[0][:120]})") from None


def _check_meta(meta: dict, source) -> None:
    layers = meta.get("layers")
    if not isinstance(layers, list) or not layers or not all(isinstance(a, str) and a in ACTIVATIONS for a in layers):
        raise _fail(source, f"layers = {str(layers)[:80]} is not allowed: expected a list of activations "
                            f"({', '.join(ACTIVATIONS)})")
    if meta.get("output") not in OUTPUTS:
        raise _fail(source, f"output = {str(meta.get('output'))[:40]!r} is not allowed: expected one of {', '.join(OUTPUTS)}")
    space = meta.get("action_space")
    if not isinstance(space, dict) or space.get("type") not in ("box", "discrete"):
        raise _fail(source, "action_space must be {type: box, low, high} or {type: discrete, n}")
    if space["type"] == "discrete" and not (isinstance(space.get("n"), int) and space["n"] >= 2):
        raise _fail(source, f"action_space.n = {str(space.get('n'))[:20]} is not allowed: expected an integer >= 2")
    if (space["type"] == "discrete") != (meta["output"] == "argmax"):
        raise _fail(source, f"output {meta['output']!r} does not fit a {space['type']} action space")
    norm = meta.get("normalization")
    if norm is not None and not (isinstance(norm, dict) and all(isinstance(norm.get(k), (int, float)) and norm[k] >= 0
                                                                for k in ("clip_obs", "epsilon"))):
        raise _fail(source, "normalization must be null or {clip_obs: number, epsilon: number}")
    if not isinstance(meta.get("observation_size"), int) or not isinstance(meta.get("algo"), str):
        raise _fail(source, "observation_size (an integer) and algo (a name) are required")
    names = meta.get("observation_names")
    if names is not None and not (isinstance(names, list) and len(names) == meta["observation_size"]
                                  and all(isinstance(n, str) for n in names)):
        raise _fail(source, "observation_names must be a list of observation_size names")


def load_policy(folder: str | Path) -> Policy:
    """Read a policy folder (``policy.json`` + ``weights.npz``), checking that every array fits."""
    folder = Path(folder)
    meta = _read_json(folder / POLICY_FILE)
    source = folder / POLICY_FILE
    _check_meta(meta, source)
    arrays = _read_weights(folder / WEIGHTS_FILE)
    weights, size = [], meta["observation_size"]
    for i in range(len(meta["layers"])):
        w, b = arrays.get(f"layer{i}_weight"), arrays.get(f"layer{i}_bias")
        if w is None or b is None or w.ndim != 2 or w.shape[1] != size or b.shape != (w.shape[0],):
            raise _fail(folder / WEIGHTS_FILE, f"layer {i}: missing, or its shapes do not follow from {size} inputs")
        if not (np.isfinite(w).all() and np.isfinite(b).all()):
            raise _fail(folder / WEIGHTS_FILE, f"layer {i} holds non-finite weights")
        weights.append((w, b))
        size = w.shape[0]
    space = meta["action_space"]
    outputs = space["n"] if space["type"] == "discrete" else len(space.get("low", ()))
    if size != outputs or (space["type"] == "box" and len(space.get("high", ())) != outputs):
        raise _fail(source, f"the network gives {size} outputs and the action space wants {outputs}")
    mean = var = None
    if meta.get("normalization") is not None:
        mean, var = arrays.get("obs_mean"), arrays.get("obs_var")
        n = meta["observation_size"]
        if mean is None or var is None or mean.shape != (n,) or var.shape != (n,) or (var < 0).any():
            raise _fail(folder / WEIGHTS_FILE, "the policy was trained with normalised observations and its "
                                               f"statistics (obs_mean, obs_var of {n} values) are missing or malformed")
    return Policy(meta, weights, list(meta["layers"]), mean, var, str(folder))


# --- writing (needs the stable-baselines3 model) ------------------------------------------------
def layers_of(modules) -> tuple[list, list]:
    """(weights, activations) of a chain of torch modules: Linear layers, each followed by at most
    one activation."""
    import torch.nn as nn

    weights, activations = [], []
    for module in modules:
        if isinstance(module, nn.Linear):
            weights.append((module.weight.detach().cpu().numpy(), module.bias.detach().cpu().numpy()))
            activations.append("identity")
        elif isinstance(module, (nn.Tanh, nn.ReLU)) and activations:
            activations[-1] = "tanh" if isinstance(module, nn.Tanh) else "relu"
        elif isinstance(module, (nn.Flatten, nn.Identity)):
            continue
        else:
            raise ConfigError(f"cannot export a policy with a {type(module).__name__} layer: Linear, Tanh and ReLU only")
    return weights, activations


def _actor_of(model, algo: str) -> tuple[list, list, str]:
    """The deterministic actor's layers and output rule of a stable-baselines3 model."""
    from gymnasium import spaces

    discrete = isinstance(model.action_space, spaces.Discrete)
    if algo == "ppo":
        policy = model.policy
        modules = [*policy.mlp_extractor.policy_net, policy.action_net]
        output = "argmax" if discrete else ("tanh_unscale" if policy.squash_output else "clip")
    elif algo == "sac":
        modules = [*model.actor.latent_pi, model.actor.mu]
        output = "tanh_unscale"
    elif algo == "td3":
        modules = [*model.actor.mu]
        output = "unscale"  # the actor ends in Tanh
    else:
        raise ConfigError(f"cannot export a {algo!r} policy: ppo, sac and td3 only")
    weights, activations = layers_of(modules)
    return weights, activations, output


def export_policy(model, algo: str, folder: str | Path, normalizer=None, extra: dict[str, Any] | None = None) -> Path:
    """Write ``model``'s deterministic policy (and ``normalizer``'s observation statistics) to
    ``folder`` as ``policy.json`` + ``weights.npz``, each atomically."""
    weights, activations, output = _actor_of(model, algo)
    statistics = None
    if normalizer is not None and getattr(normalizer, "norm_obs", False):
        statistics = (normalizer.obs_rms.mean, normalizer.obs_rms.var, float(normalizer.clip_obs),
                      float(normalizer.epsilon))
    return export_layers(folder, algo, weights, activations, output, model.action_space,
                         int(model.observation_space.shape[0]), statistics, extra)


def export_layers(folder: str | Path, algo: str, weights: list, activations: list, output: str, space,
                  observation_size: int, statistics=None, extra: dict[str, Any] | None = None) -> Path:
    """Write a feed-forward policy (``weights`` as (W, b) per layer) to ``folder``; ``statistics``
    (mean, var, clip, epsilon) of normalised observations, or None. Both files atomically."""
    from gymnasium import spaces

    folder = Path(folder)
    action_space = ({"type": "discrete", "n": int(space.n)} if isinstance(space, spaces.Discrete) else
                    {"type": "box", "low": space.low.astype(float).tolist(), "high": space.high.astype(float).tolist()})
    arrays = {}
    for i, (w, b) in enumerate(weights):
        arrays[f"layer{i}_weight"], arrays[f"layer{i}_bias"] = w.astype(np.float64), b.astype(np.float64)
    normalization = None
    if statistics is not None:
        mean, var, clip_obs, epsilon = statistics
        arrays["obs_mean"], arrays["obs_var"] = np.asarray(mean, dtype=np.float64), np.asarray(var, dtype=np.float64)
        normalization = {"clip_obs": clip_obs, "epsilon": epsilon}
    from hev_env.envs.observation import NAMES

    meta = {"format": FORMAT, "version": VERSION, "algo": algo, "layers": activations, "output": output,
            "action_space": action_space, "observation_size": observation_size,
            "observation_names": list(NAMES) if observation_size == len(NAMES) else None,
            "normalization": normalization, **(extra or {})}
    write_atomic(folder / WEIGHTS_FILE, lambda tmp: np.savez(tmp, **arrays), suffix=".npz")
    write_atomic(folder / POLICY_FILE, lambda tmp: tmp.write_text(json.dumps(meta, indent=1)))
    return folder
