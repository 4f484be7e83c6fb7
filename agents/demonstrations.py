"""Demonstrations from the dynamic-programming optimum, for behaviour cloning (``hev train
--pretrain dp``, ``hev_agents.pretrain``).

Each episode is an episode of the training environment itself (its training cycles, its
randomised SOC, mass and speed trace, its reward weights): the DP (``hev_agents.dp``) solves that
episode's cycle from its initial state, and at every step the label is what the optimum does from
the state the car is in, in the run's action design:

* ``engine_power``, ``torque_split``: the action that makes the environment serve the DP's command
  (``env.action_for``);
* ``equivalence_factor``: the equivalence factor the optimum implies, the slope of its cost-to-go
  over the SOC (Pontryagin's costate, ``DPSolution.equivalence_factor``), over the design's range;
  ``equivalence_factor_soc``: a base factor and SOC reference that give that factor at the car's
  SOC (the base factor at the middle of its range, the reference making up the rest within its
  range); ``equivalence_residual``: that factor less the one ECMS's law gives at this step.

The action executed is the label plus Gaussian noise (``noise_std``, on the first action number):
the car then visits states a little off the optimal path, and the labels there say how the
optimum recovers (DART, Laskey et al. 2017), which is what a cloned policy needs when its own
small errors take it off that path. Cycles the DP cannot solve (a trace the vehicle cannot
follow) are skipped and counted.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from hev_env.control.accounting import litres_per_100km
from hev_env.envs.actions import EQUIVALENCE_RANGE, EQUIVALENCE_SOC_GAIN, RESIDUAL_RANGE, SOC_REFERENCE_RANGE
from hev_env.errors import ConfigError

from .dp import DynamicProgramming


@dataclass
class Demonstrations:
    observations: np.ndarray  # (N, observation size) float32, as the environment gives them
    actions: np.ndarray  # (N, action size) float32: the DP's labels
    rewards: np.ndarray  # (N,) the environment's rewards of the executed steps
    episode_ends: np.ndarray  # (N,) bool: the last step of an episode
    episodes: list = field(default_factory=list)  # per episode: cycle, steps, fuel of the executed run and the DP's
    skipped: list = field(default_factory=list)  # (cycle, why) of episodes the DP could not solve
    time_s: float = 0.0

    def summary(self) -> dict:
        """What the demonstrations are, for the run folder's pretrain.yaml."""
        ratio = [e["executed_l_per_100km"] / e["dp_l_per_100km"] for e in self.episodes if e["dp_l_per_100km"] > 0]
        return {"episodes": len(self.episodes), "steps": int(self.observations.shape[0]),
                "skipped": [{"cycle": c, "why": w} for c, w in self.skipped],
                "cycles": sorted({e["cycle"] for e in self.episodes}),
                "executed_vs_dp_fuel": (f"the executed runs (the labels with their noise) used {np.mean(ratio):.3f} "
                                        "x the DP's SOC-corrected fuel, mean over episodes") if ratio else "",
                "collect_time_s": round(self.time_s, 1)}

    def save(self, path) -> None:
        from hev_env.files import write_atomic

        write_atomic(path, lambda tmp: np.savez_compressed(
            tmp, observations=self.observations, actions=self.actions, rewards=self.rewards,
            episode_ends=self.episode_ends), suffix=".npz")


def _label(env, dp: DynamicProgramming, inputs) -> np.ndarray:
    """The DP's action from the state the environment is in (once per step: the DP's own
    controller counts its steps)."""
    if not env.actions.chooses:
        return np.asarray(env.action_for(dp.act(inputs)), dtype=np.float32).reshape(-1)
    solution = dp.solved(inputs)
    s = solution.equivalence_factor(env.session.k, inputs.soc, engine_temp_c=inputs.engine_temp_c, held=inputs.warm_up)
    low, high = EQUIVALENCE_RANGE
    if not np.isfinite(s):  # beyond the cost-to-go's reach: as far as the range goes, the way the SOC must move
        s = high if inputs.soc < solution.soc_initial else low
    if env.actions.mode == "equivalence_factor":
        return np.array([np.clip(2.0 * (s - low) / (high - low) - 1.0, -1.0, 1.0)], dtype=np.float32)
    if env.actions.mode == "equivalence_residual":  # the change to the law's factor of this step
        base = env._chooser.law.peek(inputs.speed_mps, inputs.soc, inputs.warm_up)
        return np.array([np.clip((s - base) / RESIDUAL_RANGE, -1.0, 1.0)], dtype=np.float32)
    # equivalence_factor_soc: the base factor at the middle of its range where the reference can
    # make up the rest (s = s0 + G (reference - soc)), the reference at its bound and s0 the rest beyond
    ref_low, ref_high = SOC_REFERENCE_RANGE
    middle = 0.5 * (low + high)
    reference = float(np.clip(inputs.soc + (s - middle) / EQUIVALENCE_SOC_GAIN, ref_low, ref_high))
    s0 = s - EQUIVALENCE_SOC_GAIN * (reference - inputs.soc)
    return np.array([np.clip(2.0 * (s0 - low) / (high - low) - 1.0, -1.0, 1.0),
                     2.0 * (reference - ref_low) / (ref_high - ref_low) - 1.0], dtype=np.float32)


def refuse_a_lag(factor_time_constant_s) -> None:
    """The DP's labels are each step's factor: a lagged one would need labels that anticipate the lag."""
    if factor_time_constant_s:
        raise ConfigError("--pretrain dp labels the factor of each step: it does not take factor_time_constant_s "
                          "(a lagged factor would need labels that anticipate the lag)")


def collect(env_kwargs: dict, episodes: int, seed: int, noise_std: float = 0.1, progress=None) -> Demonstrations:
    """``episodes`` demonstrated episodes of the environment ``env_kwargs`` seeded ``seed``
    (see the module docstring); ``progress(i, episodes)`` hears each one."""
    from hev_env.envs import PowerSplitHEVEnv

    if not (isinstance(episodes, int) and episodes >= 1):
        raise ConfigError(f"pretrain_episodes = {episodes!r} is not allowed: expected a whole number >= 1")
    if not (np.isfinite(noise_std) and 0.0 <= noise_std <= 1.0):
        raise ConfigError(f"pretrain_noise = {noise_std!r} is not allowed: expected a number 0 to 1 (action units)")
    env = PowerSplitHEVEnv(**env_kwargs)
    if not env.actions.continuous:
        raise ConfigError("--pretrain dp clones into a continuous policy: the discrete action space is not supported")
    refuse_a_lag(env.factor_time_constant_s)
    rng = np.random.default_rng(seed + 7919)  # the executed actions' noise, apart from the env's own stream
    obs_rows, act_rows, rewards, ends, record, skipped = [], [], [], [], [], []
    start = time.perf_counter()
    first = True
    while len(record) < episodes:
        obs, _ = env.reset(seed=seed) if first else env.reset()
        first = False
        session = env.session
        dp = DynamicProgramming()
        dp.reset(env._episode_vehicle, session.cycle, env.control_dt_s)
        try:
            label = _label(env, dp, env.supervisory_input())
        except ConfigError as exc:  # e.g. a speed-scaled trace the vehicle cannot follow
            skipped.append((session.cycle.name, str(exc)))
            if len(skipped) > 3 * episodes:
                raise ConfigError(f"--pretrain dp: the DP could not solve {len(skipped)} of the training cycles "
                                  f"(the last: {exc})") from None
            continue
        done = False
        while not done:
            executed = label.copy()
            executed[0] = np.clip(executed[0] + noise_std * rng.standard_normal(), -1.0, 1.0)
            obs_rows.append(obs)
            act_rows.append(label)
            obs, reward, term, trunc, _ = env.step(executed)
            rewards.append(reward)
            done = term or trunc
            ends.append(done)
            if not done:
                label = _label(env, dp, env.supervisory_input())
        metrics = session.metrics()
        dp_kg = dp.solution.fuel_to(dp.solution.soc_initial)  # its own replay, priced to end where it began
        record.append({"cycle": session.cycle.name, "steps": session.k, "terminated": bool(term),
                       "executed_l_per_100km": round(float(metrics["soc_corrected_l_per_100km"]), 4),
                       "dp_l_per_100km": round(float(litres_per_100km(
                           dp_kg, env._episode_vehicle.engine.fuel_density_kg_per_l, metrics["distance_km"])), 4)})
        if progress is not None:
            progress(len(record), episodes)
    env.close()
    return Demonstrations(np.asarray(obs_rows, np.float32), np.asarray(act_rows, np.float32),
                          np.asarray(rewards, np.float64), np.asarray(ends, bool), record, skipped,
                          time.perf_counter() - start)
