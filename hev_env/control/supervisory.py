"""The supervisory controller interface: where a rule, ECMS, DP or an RL agent plugs in.

Once per control step the simulation hands the controller a :class:`SupervisoryInput` and gets
back a :class:`SupervisoryCommand`: the engine power request (zero or below a small threshold:
engine off, EV) and the generator-brake request. The low-level control does the rest.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError


@dataclass(frozen=True)
class SupervisoryInput:
    time_s: float
    speed_mps: float
    target_speed_mps: float
    target_speed_next_mps: float  # the cycle's target one control step ahead
    accel_mps2: float
    demand_power_w: float  # the driver's wheel power demand at the end of the last step
    grade: float
    soc: float
    battery_temp_c: float
    discharge_limit_w: float
    charge_limit_w: float
    engine_on: bool
    engine_speed_rad_s: float
    gen_brake_locked: bool


@dataclass(frozen=True)
class SupervisoryCommand:
    engine_power_w: float
    gen_brake: bool = False


def kinetic_soc_per_speed_squared(vehicle, soc: float) -> float:
    """The car's kinetic energy as battery SOC, per (m/s)^2: 0.5 m / (Ah 3600 OCV(soc)).

    The supervisory controllers (rule, ECMS) and the environment's reward lower their SOC target
    at speed by a share of it, to keep room for the charge braking will bring back."""
    bat = vehicle.battery
    ocv = float(np.interp(soc, bat.open_circuit_voltage.x, bat.open_circuit_voltage.y))
    return 0.5 * vehicle.vehicle.test_mass_kg / (bat.capacity_ah * 3600.0 * ocv)


class SupervisoryController:
    """Base class: override :meth:`act`; :meth:`reset` is called before each run."""

    name = "controller"

    def reset(self, vehicle, cycle, control_dt_s: float) -> None:
        pass

    def act(self, inputs: SupervisoryInput) -> SupervisoryCommand:
        raise NotImplementedError


# Controllers by name, as "module:attribute" so that naming one imports only what it needs.
CONTROLLERS = {"rule": "agents.rule_based:RuleBasedVSC", "ecms": "agents.ecms:ECMS", "dp": "agents.dp:DynamicProgramming",
               "ppo": "agents.sb3:shipped_ppo"}


def register_controller(name: str, entry_point: str) -> None:
    CONTROLLERS[name] = entry_point


def make_controller(spec) -> SupervisoryController:
    """A controller object, one built by registered name (``"rule"``, ``"ecms"``, ``"dp"``,
    ``"ppo"`` - the shipped policy), or a trained policy as ``ALGO:PATH`` (``ppo:runs/x``)."""
    if isinstance(spec, SupervisoryController) or hasattr(spec, "act"):
        return spec
    name = str(spec)
    algo, sep, path = name.partition(":")
    if sep and algo in ("ppo", "sac", "td3"):
        from agents.sb3 import SB3Controller

        return SB3Controller(path, algo)
    if name not in CONTROLLERS:
        import difflib

        close = difflib.get_close_matches(name, list(CONTROLLERS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ConfigError(f"unknown controller {name!r}{hint} (available: {', '.join(CONTROLLERS)})")
    module, attr = CONTROLLERS[name].split(":")
    return getattr(importlib.import_module(module), attr)()
