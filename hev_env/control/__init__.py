"""Driver model, low-level powertrain control and the supervisory interface."""

from .supervisory import (
    CONTROLLERS, SupervisoryCommand, SupervisoryController, SupervisoryInput, kinetic_soc_per_speed_squared,
    make_controller, register_controller,
)

__all__ = ["SupervisoryCommand", "SupervisoryController", "SupervisoryInput", "make_controller",
           "register_controller", "CONTROLLERS", "kinetic_soc_per_speed_squared"]
