"""Engine thermal model (docs/model.md §2.4): one lumped mass for the block and its coolant.

    C dT/dt = s (P_fuel - T_eng omega) - (G_amb + u(T) G_rad) (T - T_amb)
    u(T)    = clip((T - T_open) / (T_full - T_open), 0, 1)        (the thermostat's opening)

A share ``s`` of the waste heat (the fuel's power less the brake power; while the engine is
motored without fuel, the friction it absorbs) warms the mass; it loses heat to the ambient
through ``G_amb`` and, once the thermostat opens, through the radiator, which holds it near the
thermostat's range. A parked engine cools through ``G_amb`` alone. The explicit update is exact
enough: ``dt G / C`` is below 1e-3 at any plant step.

Below the maps' (warm) temperature the engine's friction and pumping torque grows as the oil
thickens, ``k(T) = (T / T_warm)^-n`` (kelvin), and the fuel the map gives is that of the brake
torque plus the extra friction (``engine.engine_step``).
"""

from typing import NamedTuple

import numpy as np

from ._jit import jit


class EngineThermalParams(NamedTuple):
    modelled: bool  # False: the engine is always at its warm temperature
    heat_capacity_j_per_k: float
    heat_share: float
    ambient_conductance_w_per_k: float
    thermostat_open_k: float
    thermostat_full_k: float
    radiator_conductance_w_per_k: float


@jit
def thermostat_opening(p, temp_k):
    """The thermostat's opening, 0 (closed) to 1."""
    return min(max((temp_k - p.thermostat_open_k) / (p.thermostat_full_k - p.thermostat_open_k), 0.0), 1.0)


@jit
def heat_loss_w(p, temp_k, ambient_k):
    """Heat the mass loses to the ambient [W], through the engine bay and the radiator."""
    conductance = p.ambient_conductance_w_per_k + thermostat_opening(p, temp_k) * p.radiator_conductance_w_per_k
    return conductance * (temp_k - ambient_k)


@jit
def engine_temperature_step(p, temp_k, fuel_power_w, brake_power_w, ambient_k, dt):
    """The lumped mass's temperature after a step with the engine's fuel and brake power [W]."""
    if not p.modelled:
        return temp_k
    heat_in = p.heat_share * max(fuel_power_w - brake_power_w, 0.0)
    return temp_k + dt * (heat_in - heat_loss_w(p, temp_k, ambient_k)) / p.heat_capacity_j_per_k


def soak_temperature(p: EngineThermalParams, temp_k: float, ambient_k: float, duration_s: float) -> float:
    """The temperature of a parked engine after ``duration_s``: the coolant pump stops with the
    engine, so the radiator carries no heat and the mass cools through the engine bay alone, an
    exact exponential (docs/model.md §2.4)."""
    if not p.modelled:
        return temp_k
    return ambient_k + (temp_k - ambient_k) * np.exp(-duration_s * p.ambient_conductance_w_per_k / p.heat_capacity_j_per_k)
