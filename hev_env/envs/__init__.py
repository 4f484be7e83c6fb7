"""Gymnasium environments of hev_env."""

from .power_split import PowerSplitHEVEnv
from .vector import PowerSplitHEVVectorEnv

ENV_ID = "hev_env/PowerSplitHEV-v0"

__all__ = ["PowerSplitHEVEnv", "PowerSplitHEVVectorEnv", "ENV_ID"]
