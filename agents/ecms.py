"""Equivalent consumption minimisation strategy (ECMS) with an adaptive equivalence factor.

Each control step, over a candidate set of engine power requests (engine off, then
``power_levels`` values up to the engine's peak, each in power-split and, where the generator
brake allows it, in parallel mode), pick the one that minimises

    fuel power + s * battery chemical power,    s = s0 + soc_gain * (target - soc)

evaluated on the vehicle's quasi-static maps (``hev_env.control.quasi_static``) for the speed and
acceleration the driver is about to ask. The SOC-feedback term on ``s`` makes it charge-sustaining;
the target is lowered at speed by the share of the kinetic energy braking will return.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from hev_env.control import SupervisoryCommand, SupervisoryController, SupervisoryInput
from hev_env.control.quasi_static import QuasiStaticModel
from hev_env.schema import load, non_negative, number, positive


@dataclass(frozen=True, kw_only=True)
class EcmsConfig:
    equivalence_factor: float = positive()
    soc_gain: float = non_negative()
    soc_target: float = number(0.0, 1.0)
    regen_reserve_efficiency: float = number(0.0, 1.0)
    power_levels: int = number(2, 200, integer=True)
    engine_min_power_w: float = non_negative()
    start_penalty_g: float = non_negative()
    min_on_time_s: float = non_negative()


def load_ecms_config(source: str | Path | Mapping | None = None, overrides: Mapping[str, Any] | None = None) -> EcmsConfig:
    if source is None:
        raw, name = yaml.safe_load(resources.files("agents").joinpath("ecms.yaml").read_text()), "ecms.yaml"
    elif isinstance(source, Mapping):
        raw, name = dict(source), "ecms config"
    else:
        raw, name = yaml.safe_load(Path(source).read_text()), str(source)
    return load(EcmsConfig, {**raw, **(overrides or {})}, name)


class ECMS(SupervisoryController):
    name = "ecms"

    def __init__(self, config: EcmsConfig | str | Path | Mapping | None = None):
        self.config = config if isinstance(config, EcmsConfig) else load_ecms_config(config)

    def reset(self, vehicle, cycle, control_dt_s: float) -> None:
        c = self.config
        self.dt = control_dt_s
        self.model = QuasiStaticModel(vehicle)
        levels = np.linspace(c.engine_min_power_w, self.model.line.max_power_w, c.power_levels)
        split = np.concatenate([[0.0], levels])
        self.power = np.concatenate([split, levels])
        self.parallel = np.concatenate([np.zeros(split.size, bool), np.ones(levels.size, bool)])
        if not self.model.has_gen_brake:
            self.power, self.parallel = split, np.zeros(split.size, bool)
        bat = vehicle.battery
        ocv = float(np.interp(c.soc_target, bat.open_circuit_voltage.x, bat.open_circuit_voltage.y))
        self._battery_j = bat.capacity_ah * 3600.0 * ocv
        self._mass = vehicle.vehicle.test_mass_kg
        self._on_for = 0.0
        self._engine_on = False

    def act(self, s: SupervisoryInput) -> SupervisoryCommand:
        c, m = self.config, self.model
        accel = (s.target_speed_next_mps - s.speed_mps) / self.dt  # what the driver is about to ask
        speed = max(0.5 * (s.speed_mps + s.target_speed_next_mps), 0.0)
        ev = m.evaluate(speed, accel, s.grade, self.power, self.parallel, s.discharge_limit_w, s.charge_limit_w)
        _, chem = m.soc_rate(s.soc, ev.battery_power_w)
        target = c.soc_target - c.regen_reserve_efficiency * 0.5 * self._mass * s.speed_mps**2 / self._battery_j
        equivalence = max(c.equivalence_factor + c.soc_gain * (target - s.soc), 0.0)
        cost = ev.fuel_kg_s * m.lhv + equivalence * chem
        if not self._engine_on:
            cost = cost + (self.power > 0) * c.start_penalty_g * 1e-3 * m.lhv / self.dt
        elif self._on_for < c.min_on_time_s:
            cost = np.where(self.power > 0, cost, np.inf)  # keep a freshly started engine running
        cost = np.where(ev.feasible, cost, np.inf)
        if not np.isfinite(cost).any():  # nothing meets every limit: ask for all the engine has
            k = int(np.argmax(np.where(self.parallel, -1.0, self.power)))
        else:
            k = int(np.argmin(cost))
        on = self.power[k] > 0
        self._on_for = self._on_for + self.dt if (on and self._engine_on) else 0.0
        self._engine_on = on
        return SupervisoryCommand(float(self.power[k]), bool(self.parallel[k]))
