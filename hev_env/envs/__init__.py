"""Gymnasium environments of hev_env."""

from .power_split import PowerSplitHEVEnv
from .vector import PowerSplitHEVVectorEnv, run_episodes

ENV_ID = "hev_env/PowerSplitHEV-v0"

__all__ = ["PowerSplitHEVEnv", "PowerSplitHEVVectorEnv", "run_episodes", "ENV_ID"]
