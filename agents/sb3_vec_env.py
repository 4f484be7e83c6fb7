"""Stable-Baselines3's VecEnv over hev_env's batched environment: every vehicle of a training run in
one process, stepped by one compiled call (instead of a process per environment).

SB3's convention is Gymnasium's same-step autoreset: a vehicle whose episode ends is reset at
once; its last observation is ``info["terminal_observation"]``, ``info["TimeLimit.truncated"]``
says the end was a truncation (the cycle's end), and its reset info goes to ``reset_infos``. The
infos are the single env's, one dict per vehicle, as SB3's DummyVecEnv of Monitor-less single
envs would give them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from hev_env.envs import PowerSplitHEVVectorEnv
from hev_env.envs.vector import vehicle_infos
from hev_env.errors import ConfigError


class BatchedVecEnv(VecEnv):
    """``BatchedVecEnv(PowerSplitHEVVectorEnv(n, autoreset_mode="same_step", **env_kwargs))``, or
    :meth:`make` with the env arguments."""

    def __init__(self, venv: PowerSplitHEVVectorEnv):
        if venv.autoreset_mode != AutoresetMode.SAME_STEP:
            raise ConfigError("BatchedVecEnv needs a PowerSplitHEVVectorEnv with autoreset_mode='same_step' "
                              f"(SB3's convention), not {venv.autoreset_mode.name.lower()}")
        self.venv = venv
        self._actions: np.ndarray | None = None
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)

    @classmethod
    def make(cls, num_envs: int, **env_kwargs: Any) -> "BatchedVecEnv":
        return cls(PowerSplitHEVVectorEnv(num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **env_kwargs))

    def reset(self):
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        options = [dict(o or {}) for o in self._options]
        if any(o != options[0] for o in options):
            raise ConfigError("BatchedVecEnv: reset options must be the same for every vehicle")
        obs, info = self.venv.reset(seed=seeds, options=options[0] or None)
        self.reset_infos = vehicle_infos(info, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos = vehicle_infos(info, self.num_envs)
        if dones.any():
            ended = vehicle_infos(info["final_info"], self.num_envs)
            for i in np.flatnonzero(dones):
                reset_info = infos[i]  # the reset's info goes to reset_infos, the ended step's to infos
                reset_info.pop("final_obs"), reset_info.pop("final_info")
                self.reset_infos[i] = reset_info
                infos[i] = {**ended[i], "terminal_observation": info["final_obs"][i]}
        for one, end in zip(infos, (truncated & ~terminated).tolist()):
            one["TimeLimit.truncated"] = end
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    # --- attribute access: of the vehicles' single envs (configuration; their sessions are the batch's)
    def _targets(self, indices):
        return [self.venv._envs[i] for i in self._get_indices(indices)]

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        if attr_name == "render_mode":
            return [None for _ in self._get_indices(indices)]
        return [getattr(env, attr_name) for env in self._targets(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        for env in self._targets(indices):
            setattr(env, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        if method_name in ("reset", "step"):  # a vehicle's single env would leave the batch's rows behind
            raise ConfigError(f"BatchedVecEnv.env_method({method_name!r}): the vehicles step and reset together, "
                              "through this VecEnv's own reset() and step()")
        return [getattr(env, method_name)(*method_args, **method_kwargs) for env in self._targets(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
