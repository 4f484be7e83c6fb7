"""Behaviour cloning of DP demonstrations into a PPO policy before its RL training (``hev train
--pretrain dp``; the demonstrations: ``hev_agents.demonstrations``).

The actor's mean action is fitted to the DP's labels (least squares; its exploration width stays
the configured ``log_std_init``), and the critic to the discounted return of the demonstrations'
rewards (the demonstrator's value, close to the clone's), so that PPO's first updates do not pull
a cloned actor along a random critic's gradient. The observation and
reward statistics of ``VecNormalize`` are set from the demonstrations first, so the networks learn
on the inputs and rewards they will see. One episode in ten is held out of the fit and its loss
reported, to show whether the clone generalises or only remembers.
"""

from __future__ import annotations

import time

import numpy as np

from hev_env.errors import ConfigError

from .demonstrations import Demonstrations, refuse_a_lag

DEFAULTS = {"pretrain_episodes": 32, "pretrain_noise": 0.1, "pretrain_epochs": 30, "pretrain_learning_rate": 1e-3}
SOURCES = ("dp",)
VALUE_WEIGHT = 0.5  # the critic's share of the loss (PPO's own vf_coef default)


def settings(params: dict) -> dict:
    """The run's pretraining settings, checked (``pretrain`` is None or 'dp')."""
    source = params.get("pretrain")
    if source is not None and source not in SOURCES:
        raise ConfigError(f"pretrain = {source!r} is not allowed: expected one of {', '.join(SOURCES)} (or none)")
    out = {key: params.get(key, default) for key, default in DEFAULTS.items()}
    for key in ("pretrain_episodes", "pretrain_epochs"):
        v = out[key]
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ConfigError(f"{key} = {v!r} is not allowed: expected a whole number >= 1")
    for key, (lo, hi) in (("pretrain_noise", (0.0, 1.0)), ("pretrain_learning_rate", (1e-7, 1.0))):
        v = out[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
            raise ConfigError(f"{key} = {v!r} is not allowed: expected a number {lo:g} to {hi:g}")
    if source is not None and params.get("algo", "ppo") != "ppo":
        raise ConfigError(f"pretrain: dp clones into PPO's actor-critic; {params['algo']} is not supported")
    if source is not None and (params.get("env_kwargs") or {}).get("continuous", True) is False:
        raise ConfigError("pretrain: dp clones into a continuous policy: env_kwargs.continuous: false is not supported")
    if source is not None:
        refuse_a_lag((params.get("env_kwargs") or {}).get("factor_time_constant_s"))
    gamma = params.get("gamma", 0.99)
    if source is not None and not (isinstance(gamma, (int, float)) and 0.0 < gamma < 1.0):
        raise ConfigError(f"pretrain: dp needs gamma < 1 (the critic's returns are discounted), got {gamma!r}")
    return {"pretrain": source, **out}


def _discounted(rewards: np.ndarray, ends: np.ndarray, gamma: float, forward: bool) -> np.ndarray:
    """Forward: VecNormalize's running return (reset after each episode's end); backward: each
    step's discounted return to the episode's end."""
    out, acc = np.empty_like(rewards), 0.0
    order = range(rewards.size) if forward else range(rewards.size - 1, -1, -1)
    for i in order:
        if not forward and ends[i]:
            acc = 0.0
        acc = acc * gamma + rewards[i]
        out[i] = acc
        if forward and ends[i]:
            acc = 0.0
    return out


def _steps_to_end(ends: np.ndarray) -> np.ndarray:
    """Each row's steps to its episode's last row (0 there)."""
    out, left = np.empty(ends.size, dtype=np.int64), 0
    for i in range(ends.size - 1, -1, -1):
        left = 0 if ends[i] else left + 1
        out[i] = left
    return out


def _episode_split(ends: np.ndarray) -> np.ndarray:
    """A mask of the rows in every tenth episode (the held-out part)."""
    episode = np.concatenate([[0], np.cumsum(ends[:-1])])
    return episode % 10 == 9


def clone(model, normalizer, demos: Demonstrations, epochs: int, learning_rate: float, seed: int,
          batch_size: int = 256) -> dict:
    """Fit ``model``'s policy (PPO) to ``demos``; the losses, for pretrain.yaml."""
    import torch

    start = time.perf_counter()
    obs, rewards = demos.observations.astype(np.float64), demos.rewards
    gamma = float(model.gamma)
    if normalizer is not None:
        normalizer.obs_rms.mean, normalizer.obs_rms.var = obs.mean(axis=0), obs.var(axis=0)
        normalizer.obs_rms.count = float(obs.shape[0])
        running = _discounted(rewards, demos.episode_ends, gamma, forward=True)
        normalizer.ret_rms.mean, normalizer.ret_rms.var = float(running.mean()), float(running.var())
        normalizer.ret_rms.count = float(running.size)
        obs = normalizer.normalize_obs(obs)
        rewards = normalizer.normalize_reward(rewards)
    returns = _discounted(np.asarray(rewards, np.float64), demos.episode_ends, gamma, forward=False)
    # an episode ends at the cycle's end, a truncation PPO bootstraps from the critic: the returns
    # cut there are short of what the critic is to learn, so the last 1 / (1 - gamma) steps of each
    # episode are left out of its fit (the observation has no time-to-go to tell them apart)
    valued = _steps_to_end(demos.episode_ends) >= int(round(1.0 / (1.0 - gamma)))
    held = _episode_split(demos.episode_ends)
    if held.all() or not held.any():  # fewer than ten episodes: hold out nothing
        held = np.zeros_like(held)
    policy = model.policy
    device = policy.device
    tensors = [torch.as_tensor(a, dtype=torch.float32, device=device) for a in (obs, demos.actions, returns, valued)]
    fit = np.flatnonzero(~held)
    optimiser = torch.optim.Adam(policy.parameters(), lr=learning_rate)
    generator = np.random.default_rng(seed)

    def losses(rows):
        o, a, r, m = (t[rows] for t in tensors)
        mean = policy.get_distribution(o).distribution.mean
        value = policy.predict_values(o).flatten()
        return torch.mean((mean - a) ** 2), torch.sum(m * (value - r) ** 2) / torch.clamp(torch.sum(m), min=1.0)

    def measured(rows) -> tuple[float, float]:
        with torch.no_grad():
            a, v = losses(torch.as_tensor(rows, device=device))
        return float(a), float(v)

    before = measured(fit)
    policy.set_training_mode(True)
    for _ in range(epochs):
        for chunk in np.array_split(generator.permutation(fit), max(fit.size // batch_size, 1)):
            action_loss, value_loss = losses(torch.as_tensor(chunk, device=device))
            optimiser.zero_grad()
            (action_loss + VALUE_WEIGHT * value_loss).backward()
            optimiser.step()
    policy.set_training_mode(False)
    after = measured(fit)
    record = {"epochs": epochs, "learning_rate": learning_rate, "fitted_steps": int(fit.size),
              "action_mse_before": round(before[0], 5), "action_mse_after": round(after[0], 5),
              "value_mse_before": round(before[1], 5), "value_mse_after": round(after[1], 5)}
    if held.any():
        held_action, held_value = measured(np.flatnonzero(held))
        record.update(held_out_steps=int(held.sum()), held_out_action_mse=round(held_action, 5),
                      held_out_value_mse=round(held_value, 5))
    record["fit_time_s"] = round(time.perf_counter() - start, 1)
    return record
