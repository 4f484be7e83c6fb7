"""Quasi-static engine maps for the supervisory and low-level control.

The optimal operating line: for each engine power, the speed (and torque) that burns the least
fuel, found by searching the fuel map along constant-power curves. It is what a production
power-split controller puts the engine on when it is free to choose its speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import EngineConfig

RPM = np.pi / 30.0


@dataclass(frozen=True)
class OperatingLine:
    power_w: np.ndarray  # engine brake power grid, from 0
    speed_rad_s: np.ndarray  # least-fuel speed at each power (non-decreasing)
    torque_nm: np.ndarray
    fuel_kg_s: np.ndarray  # fuel rate on the line
    max_power_w: float

    def efficiency(self, lhv_j_per_kg: float) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.fuel_kg_s > 0, self.power_w / (self.fuel_kg_s * lhv_j_per_kg), 0.0)


def _bilinear(x0, x1, z, q0, q1):
    i = np.clip(np.searchsorted(x0, q0) - 1, 0, x0.size - 2)
    j = np.clip(np.searchsorted(x1, q1) - 1, 0, x1.size - 2)
    wi = np.clip((q0 - x0[i]) / (x0[i + 1] - x0[i]), 0.0, 1.0)
    wj = np.clip((q1 - x1[j]) / (x1[j + 1] - x1[j]), 0.0, 1.0)
    return ((1 - wi) * ((1 - wj) * z[i, j] + wj * z[i, j + 1]) + wi * ((1 - wj) * z[i + 1, j] + wj * z[i + 1, j + 1]))


def optimal_operating_line(engine: EngineConfig, n_power: int = 60, n_speed: int = 200) -> OperatingLine:
    """Least-fuel speed for each power between 0 and the engine's peak power."""
    speeds = np.linspace(engine.idle_speed_rpm, min(engine.max_speed_rpm, engine.max_torque.x[-1]), n_speed) * RPM
    t_max = np.interp(speeds, engine.max_torque.x * RPM, engine.max_torque.y)
    max_power = float((speeds * t_max).max())
    powers = np.linspace(0.0, max_power, n_power)
    fuel_x0 = engine.fuel_map.x * RPM
    fuel_z = engine.fuel_map.z * 1e-3
    best_speed = np.empty(n_power)
    best_fuel = np.empty(n_power)
    for k, power in enumerate(powers):
        torque = power / speeds
        feasible = torque <= t_max
        fuel = np.where(feasible, _bilinear(fuel_x0, engine.fuel_map.y, fuel_z, speeds, torque), np.inf)
        j = int(np.argmin(fuel))
        best_speed[k], best_fuel[k] = speeds[j], fuel[j]
    best_speed = np.maximum.accumulate(best_speed)  # a monotonic line: no speed jumps down as power rises
    torque = powers / best_speed
    fuel = _bilinear(fuel_x0, engine.fuel_map.y, fuel_z, best_speed, torque)
    return OperatingLine(powers, best_speed, torque, fuel, max_power)
