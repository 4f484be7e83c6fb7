"""Gymnasium environments of hev_env."""

from .power_split import PowerSplitHEVEnv

ENV_ID = "hev_env/PowerSplitHEV-v0"

__all__ = ["PowerSplitHEVEnv", "ENV_ID"]
