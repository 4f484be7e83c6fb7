"""``hev train --algo rllib-ppo``: RLlib's PPO (Ray's new API stack) on the batched environment,
``num_env_runners`` runner processes of ``vehicles`` vehicles each, and its policy written in the
project's data-only format, so that ``--controller ppo:RUN`` drives it in ``hev simulate`` and
``hev benchmark`` like any trained run.

Each env runner builds its vehicles with ``gymnasium.make_vec(..., vectorization_mode=
"vector_entry_point")``: one PowerSplitHEVVectorEnv stepped by one compiled call. The env id carries
its module (``hev_env:hev_env/PowerSplitHEV-v0``) because the runners are fresh processes that have
not imported hev_env (with the plain id they stop with "Namespace hev_env not found").

The run folder: ``config.yaml``, ``command.txt``, ``progress.csv`` (per training iteration: env
steps, mean episode return) and ``policy.json`` + ``weights.npz``. RLlib's default PPO network: an
actor MLP of two tanh layers of 256 and a linear head giving the action's mean and log-std; the
deterministic action is the mean, clipped to the [-1, 1] Box (RLlib's ``normalize_actions`` maps
[-1, 1] onto the space's bounds, which are [-1, 1] here).
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

import hev_env
from hev_env.errors import ConfigError
from hev_env.files import write_text_atomic

from .distributed import connect
from .policy import TRAINING_ONLY_ENV_KWARGS, export_layers, with_whole_law

ENV_ID = "hev_env:hev_env/PowerSplitHEV-v0"
DEFAULTS = {"rollout_fragment_length": 64, "minibatch_size": 256, "num_epochs": 4, "lr": 3e-4, "gamma": 0.99}


def ppo_config(env_config: Mapping[str, Any], env_runners: int = 1, vehicles: int = 16, seed: int = 0,
               rollout: int = DEFAULTS["rollout_fragment_length"]):
    """RLlib's PPOConfig on the batched env: ``env_runners`` runners (0: sample in this process) of
    ``vehicles`` vehicles, a train batch of one rollout from each vehicle."""
    from ray.rllib.algorithms.ppo import PPOConfig

    batch = max(env_runners, 1) * vehicles * rollout
    return (
        PPOConfig()
        .environment(ENV_ID, env_config=dict(env_config))
        .env_runners(num_env_runners=env_runners, num_envs_per_env_runner=vehicles,
                     gym_env_vectorize_mode="vector_entry_point", rollout_fragment_length=rollout)
        .training(train_batch_size_per_learner=batch, minibatch_size=min(DEFAULTS["minibatch_size"], batch),
                  num_epochs=DEFAULTS["num_epochs"], lr=DEFAULTS["lr"], gamma=DEFAULTS["gamma"])
        .debugging(seed=seed)
    )


def actor_layers(module) -> tuple[list, list]:
    """(weights, activations) of the deterministic actor of RLlib's default PPO module: the actor
    encoder's MLP, then the head's rows that give the action's mean."""
    from .policy import layers_of

    try:
        encoder = list(module.encoder.actor_encoder.net.mlp)
        head = list(module.pi.net.mlp)
    except AttributeError:
        raise ConfigError(f"cannot export an RLlib {type(module).__name__}: only the default PPO module "
                          "(an actor MLP and a linear head)") from None
    weights, activations = layers_of(encoder + head)
    w, b = weights[-1]
    actions = w.shape[0] // 2  # the head gives [mean, log_std]
    weights[-1] = (w[:actions], b[:actions])
    return weights, activations


def train_rllib(out: str | Path, timesteps: int = 100_000, env_runners: int = 1, vehicles: int = 16, seed: int = 0,
                env_kwargs: Mapping[str, Any] | None = None, address: str | None = None, command: str = "",
                progress: bool = True) -> Path:
    """Train RLlib's PPO into ``out`` until ``timesteps`` env steps were sampled; write its policy."""
    from hev_env.envs import PowerSplitHEVEnv

    out = Path(out)
    if (out / "policy.json").exists() or (out / "config.yaml").exists():
        raise ConfigError(f"{out}: a run is already there; choose another --out")
    for name, value, least in (("timesteps", timesteps, 1), ("env_runners", env_runners, 0), ("n_envs", vehicles, 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            raise ConfigError(f"--{name.replace('_', '-')} = {value!r} is not allowed: expected a whole number >= {least}")
    env_kwargs = dict(env_kwargs or {})
    probe = PowerSplitHEVEnv(**env_kwargs)  # a bad vehicle or cycle: one line, before Ray starts
    if not probe.actions.continuous:
        raise ConfigError("rllib-ppo trains on the continuous actions only (its export writes a Box policy)")
    env_kwargs = with_whole_law(env_kwargs, probe.vehicle.name)  # (equivalence_residual: trains on and records its law)
    out.mkdir(parents=True, exist_ok=True)
    params = {"algo": "rllib-ppo", "seed": seed, "total_timesteps": timesteps, "env_runners": env_runners,
              "n_envs": vehicles, "env_kwargs": env_kwargs, **DEFAULTS}
    write_text_atomic(out / "config.yaml", yaml.safe_dump(params, sort_keys=False))
    with open(out / "command.txt", "a") as f:
        f.write((command or " ".join(sys.argv)) + "\n")
    connect(address)
    algo = ppo_config(env_kwargs, env_runners, vehicles, seed).build_algo()
    try:
        sampled, iteration = 0, 0
        with open(out / "progress.csv", "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["iteration", "env_steps", "episode_return_mean"])
            while sampled < timesteps:
                result = algo.train()
                iteration += 1
                runners = result["env_runners"]
                if "num_env_steps_sampled_lifetime" not in runners:
                    raise RuntimeError("RLlib's result has no num_env_steps_sampled_lifetime: this Ray is not one "
                                       "agents/rllib.py knows")
                sampled = int(runners["num_env_steps_sampled_lifetime"])
                writer.writerow([iteration, sampled, runners.get("episode_return_mean", float("nan"))])
                f.flush()
                if progress:
                    print(f"rllib-ppo: iteration {iteration}, {sampled} env steps, mean episode return "
                          f"{runners.get('episode_return_mean', float('nan')):.1f}", file=sys.stderr)
        module = algo.get_module()
        weights, activations = actor_layers(module)
        single = PowerSplitHEVEnv(**env_kwargs)
        vehicle = env_kwargs.get("vehicle")
        meta = {"trainer": "rllib", "vehicle": single.vehicle.name if vehicle is None or isinstance(vehicle, str)
                and "/" not in vehicle else None, "control_dt_s": single.control_dt_s, "dt_s": single.dt_s,
                "env_kwargs": {k: v for k, v in env_kwargs.items() if k not in TRAINING_ONLY_ENV_KWARGS},
                "timesteps": sampled, "hev_env_version": hev_env.__version__}
        export_layers(out, "ppo", weights, activations, "clip", single.action_space,
                      int(single.observation_space.shape[0]), None, meta)
    finally:
        algo.stop()
    return out


def deterministic_actions(module, observations: np.ndarray) -> np.ndarray:
    """What RLlib's module does, deterministically, for a batch of observations (the mean of its
    action distribution, clipped to [-1, 1]): the reference the export is tested against."""
    import torch

    with torch.no_grad():
        out = module.forward_inference({"obs": torch.as_tensor(observations, dtype=torch.float32)})
    inputs = out["action_dist_inputs"].numpy()
    return np.clip(inputs[:, : inputs.shape[1] // 2], -1.0, 1.0)
