"""How long the low-level control holds a cold engine on (docs/model.md §13.2, warm-up): the
supervisory controllers that plan ahead (the DP) need it before the run.

The estimate runs the lumped thermal model of docs/model.md §2.4 with the engine on its operating
line at the warm-up power, or at the power the cycle asks at the wheels where that is more (a
controller may ask more still and warm the engine sooner: the estimate is an upper bound).
"""

from __future__ import annotations

import numpy as np

from ..units import KELVIN
from .operating_line import operating_line

MAX_WARM_UP_S = 3600.0


def warm_up_duration_s(vehicle, engine_temp_c: float, ambient_temp_c: float, power_w=None,
                       step_s: float = 1.0) -> float:
    """Seconds until a ``vehicle`` whose engine starts at ``engine_temp_c`` reaches its warm-up
    threshold (``control.warm_up_engine_on_below_c``), running at ``control.warm_up_power_w`` or,
    where ``power_w`` (W per step of ``step_s``, e.g. what the cycle asks at the wheels) is more,
    at that; 0 without a thermal model or when already warm, at most ``MAX_WARM_UP_S``."""
    th = vehicle.engine.thermal
    threshold = vehicle.control.warm_up_engine_on_below_c
    if th is None or engine_temp_c >= threshold:
        return 0.0
    steps = int(MAX_WARM_UP_S / step_s)
    temps = warm_up_temperatures_c(vehicle, engine_temp_c, ambient_temp_c, power_w, step_s, steps, threshold)
    above = np.flatnonzero(temps[1:] >= threshold)
    return float((above[0] + 1) * step_s) if above.size else MAX_WARM_UP_S


def warm_up_temperatures_c(vehicle, engine_temp_c: float, ambient_temp_c: float, power_w=None, step_s: float = 1.0,
                           steps: int | None = None, stop_at_c: float | None = None) -> np.ndarray:
    """The engine's temperature [deg C] at the start of each of ``steps`` steps (default: one per
    entry of ``power_w``) and at the end, the engine running as in :func:`warm_up_duration_s` until
    it reaches ``stop_at_c`` (default: its warm temperature, where the thermostat opens), then
    held there: what a controller that keeps a cold engine working expects. Without a thermal
    model: the warm temperature throughout."""
    th, ctl = vehicle.engine.thermal, vehicle.control
    steps = len(power_w) if steps is None else int(steps)
    if th is None:
        return np.full(steps + 1, 90.0)
    stop_at_c = th.warm_temp_c if stop_at_c is None else stop_at_c
    line = operating_line(vehicle.engine)
    lhv = vehicle.engine.fuel_lhv_mj_per_kg * 1e6
    floor = max(ctl.warm_up_power_w, float(line.power_w[1]))
    c = th.heat_capacity_kj_per_k * 1e3
    ambient = ambient_temp_c + KELVIN
    temps = np.empty(steps + 1)
    temps[0] = temp = engine_temp_c + KELVIN
    for k in range(steps):
        if temp < stop_at_c + KELVIN:
            asked = float(power_w[k]) if power_w is not None and k < len(power_w) else 0.0
            power = min(max(floor, asked), line.max_power_w)
            heat = th.heat_share * max(float(np.interp(power, line.power_w, line.fuel_kg_s)) * lhv - power, 0.0)
            temp += step_s * (heat - th.ambient_conductance_w_per_k * (temp - ambient)) / c  # the thermostat is shut
        temps[k + 1] = temp
    return temps - KELVIN
