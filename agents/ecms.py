"""Equivalent consumption minimisation strategy (ECMS) with an adaptive equivalence factor and
start/stop hysteresis.

Each control step, over a candidate set of engine power requests (engine off, then
``power_levels`` values up to the engine's peak, each in power-split and, where the generator
brake allows it, in parallel mode), the cost of each candidate is

    fuel power + s * battery chemical power,
    s = s0 + soc_gain * (target - soc) + soc_integral_gain * integral of (target - soc) dt

evaluated on the vehicle's quasi-static maps (``hev_env.control.quasi_static``) for the speed and
acceleration the driver is about to ask. The SOC feedback (proportional plus a slow, bounded
integral that adapts s0 to the cycle) makes it charge-sustaining. The target is lowered at speed
by the share of the kinetic energy braking will return; what braking returns varies (0.3-0.6 of
it on the built-in cycles' last stops), and a cycle may end after any stop, so the feedback is
stiff enough to end every training cycle within 0.015 of its initial SOC: a weaker one saves
0.3-0.5 % of fuel and ends long cycles up to 0.06 off (``ecms.yaml``, ``scripts/tune_ecms.py``).

Engine on/off is decided with hysteresis, like a ski-rental problem: a start (or a stop, which
means a restart later) costs fuel, so the controller keeps the current engine state until the
other state's accumulated cost advantage (floored at zero) has paid for the switch:
``start_penalty_g`` to start, ``stop_penalty_g`` to stop. A large advantage (a launch) switches at
once; a marginal one never does. When the axle asks for negative torque (braking, or coasting
faster than the road load slows the car) the engine stops without waiting.
Within the chosen state the candidate of least cost is taken. An engine-off candidate that is
infeasible (power beyond the battery's limit) starts the engine at once, and vice versa.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from hev_env.control import CandidateSet, SocTarget, SupervisoryCommand, SupervisoryController, SupervisoryInput
from hev_env.control.quasi_static import QuasiStaticModel
from hev_env.schema import non_negative, number, positive
from hev_env.units import KELVIN

from .config import Configured, load_agent_config


@dataclass(frozen=True, kw_only=True)
class EcmsConfig:
    equivalence_factor: float = positive()
    soc_gain: float = non_negative()
    soc_integral_gain: float = non_negative()
    soc_integral_limit: float = non_negative()
    soc_target: float = number(0.0, 1.0)
    regen_reserve: float = number(0.0, 1.0)
    power_levels: int = number(2, 200, integer=True)
    candidate_min_power_w: float = non_negative()
    start_penalty_g: float = non_negative()
    stop_penalty_g: float = non_negative()


def load_ecms_config(source: str | Path | Mapping | None = None, overrides: Mapping[str, Any] | None = None,
                     vehicle: str | None = None) -> EcmsConfig:
    """The shipped ``ecms.yaml`` (or a file or mapping), with the entries under ``vehicles:`` for
    ``vehicle`` applied, then ``overrides``."""
    return load_agent_config(EcmsConfig, "ecms.yaml", source, overrides, vehicle)


class ECMS(Configured, SupervisoryController):
    name = "ecms"
    config_class, shipped = EcmsConfig, "ecms.yaml"

    def __init__(self, config: EcmsConfig | str | Path | Mapping | None = None):
        super().__init__(config)

    def reset(self, vehicle, cycle, control_dt_s: float) -> None:
        self.configure_for(vehicle)
        c = self.config
        self.dt = control_dt_s
        self.model = QuasiStaticModel(vehicle)
        self.candidates = CandidateSet.build(self.model.line.max_power_w, self.model.has_gen_brake, c.power_levels,
                                             c.candidate_min_power_w)
        self.power, self.parallel = self.candidates.power_w, self.candidates.parallel
        self._on = self.candidates.engine_on
        self._soc_target = SocTarget.for_vehicle(vehicle, c.soc_target, c.regen_reserve)
        self._g_to_j = 1e-3 * self.model.lhv
        self._engine_on = False
        self._integral = 0.0  # the integral term of s
        self._advantage_j = 0.0  # accumulated cost advantage of the other engine state

    def equivalence(self, s: SupervisoryInput) -> float:
        """The equivalence factor s for this step (advances the integral term)."""
        c = self.config
        error = self._soc_target(s.speed_mps) - s.soc
        lim = c.soc_integral_limit
        self._integral = float(np.clip(self._integral + c.soc_integral_gain * error * self.dt, -lim, lim))
        return max(c.equivalence_factor + c.soc_gain * error + self._integral, 0.0)

    def act(self, s: SupervisoryInput) -> SupervisoryCommand:
        c, m = self.config, self.model
        accel = (s.target_speed_next_mps - s.speed_mps) / self.dt  # what the driver is about to ask
        speed = max(0.5 * (s.speed_mps + s.target_speed_next_mps), 0.0)
        ev = m.evaluate(speed, accel, s.grade, self.power, self.parallel, s.discharge_limit_w, s.charge_limit_w,
                        engine_temp_k=s.engine_temp_c + KELVIN)
        _, chem = m.soc_rate(s.soc, ev.battery_power_w)
        cost = np.where(ev.feasible, ev.fuel_kg_s * m.lhv + self.equivalence(s) * chem, np.inf)
        j_on, j_off = float(cost[self._on].min()), float(cost[~self._on].min())
        if not (np.isfinite(j_on) or np.isfinite(j_off)):  # nothing meets every limit: ask for all the engine has
            return self._command(int(np.argmax(np.where(self.parallel, -1.0, self.power))))
        # hysteresis: switch once the other state's accumulated advantage pays for the switch
        if self._engine_on:
            self._advantage_j = max(self._advantage_j + (j_on - j_off) * self.dt, 0.0)
            braking = m.axle_torque(speed, accel, s.grade) < 0.0  # (not at rest: a low SOC may want it charging there)
            switch = not np.isfinite(j_on) or (np.isfinite(j_off) and (
                braking or self._advantage_j >= c.stop_penalty_g * self._g_to_j))
        else:
            self._advantage_j = max(self._advantage_j + (j_off - j_on) * self.dt, 0.0)
            switch = not np.isfinite(j_off) or (np.isfinite(j_on) and self._advantage_j >= c.start_penalty_g * self._g_to_j)
        on = self._engine_on != switch
        if s.warm_up and np.isfinite(j_on):
            on = True  # the low-level control holds a cold engine on: make the best of it
        if switch:
            self._advantage_j = 0.0
        return self._command(int(np.argmin(np.where(self._on == on, cost, np.inf))))

    def _command(self, k: int) -> SupervisoryCommand:
        if self._engine_on != bool(self._on[k]):
            self._advantage_j = 0.0
        self._engine_on = bool(self._on[k])
        return self.candidates.command(k)
