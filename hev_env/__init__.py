"""hev_env: a forward-facing dynamic plant of a power-split hybrid vehicle (Syed et al., IEEE TVT
2006) for energy-management research and reinforcement learning."""

from .control import controller_names, make_controller, register_controller
from .cycles import Cycle, cycle_names, load_cycle
from .errors import ConfigError, HevError, PlantFault
from .params import DEFAULT_VEHICLE, Vehicle, load_vehicle, vehicle_names
from .plant import Plant
from .simulation import Result, simulate

__version__ = "0.1.0"


def _register() -> None:
    """Register the environment once (importing the package twice must not warn)."""
    import gymnasium

    from .envs import ENV_ID

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="hev_env.envs.power_split:PowerSplitHEVEnv",
                           vector_entry_point="hev_env.envs.vector:PowerSplitHEVVectorEnv")


_register()
__all__ = ["ConfigError", "HevError", "PlantFault", "DEFAULT_VEHICLE", "Vehicle", "load_vehicle", "vehicle_names",
           "Cycle", "cycle_names", "load_cycle", "Plant", "simulate", "Result", "make_controller", "controller_names",
           "register_controller", "__version__"]
