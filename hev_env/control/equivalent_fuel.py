"""The operating point of least equivalent fuel for a given equivalence factor: the minimisation at
the heart of ECMS (the ``ecms`` controller adds the adaptive factor), and the environment's
``equivalence_factor`` action design (the agent sets the factor, this picks the point).

Each control step, over a candidate set (engine off, then engine powers up to the peak, each in
power-split and, with a generator brake, parallel mode), the cost of a candidate is

    fuel power + s * battery chemical power

on the vehicle's quasi-static maps (``control.quasi_static``) for the speed and acceleration the
driver is about to ask. Engine on/off is decided with hysteresis, like a ski-rental problem: a
start (or a stop, which means a restart later) costs fuel, so the current engine state is kept
until the other state's accumulated cost advantage (floored at zero) has paid for the switch:
``start_penalty_g`` to start, ``stop_penalty_g`` to stop. A large advantage (a launch) switches at
once; a marginal one never does. When the axle asks for negative torque (braking, or coasting
faster than the road load slows the car) the engine stops without waiting. Within the chosen
state the candidate of least cost is taken. An engine-off candidate that is infeasible (power
beyond the battery's limit) starts the engine at once, and vice versa; a cold engine held on by
the low-level control is used as well as it can be.
"""

from __future__ import annotations

import numpy as np

from ..units import KELVIN
from .quasi_static import QuasiStaticModel
from .supervisory import (CANDIDATE_MIN_POWER_W, CANDIDATE_POWER_LEVELS, CandidateSet, SupervisoryCommand,
                          SupervisoryInput)

# The defaults of the environment's chooser designs, with CANDIDATE_POWER_LEVELS (24, what the
# Escape's shipped policy trained with; the Prius's records 96). ECMS's ecms.yaml shares the
# penalties and the least power but takes 96 levels.
START_PENALTY_G = 0.1  # EST (tuned with ECMS, scripts/tune_ecms.py)
STOP_PENALTY_G = 0.2  # EST


class EquivalentFuelChooser:
    """The least equivalent-fuel operating point of ``vehicle`` each control step (see the module
    docstring); :meth:`choose` keeps the hysteresis state between steps, :meth:`reset` clears it."""

    def __init__(self, vehicle, control_dt_s: float, power_levels: int = CANDIDATE_POWER_LEVELS,
                 candidate_min_power_w: float = CANDIDATE_MIN_POWER_W, start_penalty_g: float = START_PENALTY_G,
                 stop_penalty_g: float = STOP_PENALTY_G):
        self.dt = float(control_dt_s)
        self.model = QuasiStaticModel(vehicle)
        self.candidates = CandidateSet.build(self.model.line.max_power_w, self.model.has_gen_brake, power_levels,
                                             candidate_min_power_w)
        self.power, self.parallel = self.candidates.power_w, self.candidates.parallel
        self._on = self.candidates.engine_on
        self._g_to_j = 1e-3 * self.model.lhv
        self.start_penalty_g, self.stop_penalty_g = float(start_penalty_g), float(stop_penalty_g)
        self.reset()

    def reset(self) -> None:
        self._engine_on = False
        self._advantage_j = 0.0  # accumulated cost advantage of the other engine state

    def choose(self, s: SupervisoryInput, equivalence: float) -> SupervisoryCommand:
        """The command of least ``fuel power + equivalence * battery chemical power``."""
        m = self.model
        accel = (s.target_speed_next_mps - s.speed_mps) / self.dt  # what the driver is about to ask
        speed = max(0.5 * (s.speed_mps + s.target_speed_next_mps), 0.0)
        ev = m.evaluate(speed, accel, s.grade, self.power, self.parallel, s.discharge_limit_w, s.charge_limit_w,
                        engine_temp_k=s.engine_temp_c + KELVIN)
        _, chem = m.soc_rate(s.soc, ev.battery_power_w)
        cost = np.where(ev.feasible, ev.fuel_kg_s * m.lhv + equivalence * chem, np.inf)
        j_on, j_off = float(cost[self._on].min()), float(cost[~self._on].min())
        if not (np.isfinite(j_on) or np.isfinite(j_off)):  # nothing meets every limit: ask for all the engine has
            return self._command(int(np.argmax(np.where(self.parallel, -1.0, self.power))))
        # hysteresis: switch once the other state's accumulated advantage pays for the switch
        if self._engine_on:
            self._advantage_j = max(self._advantage_j + (j_on - j_off) * self.dt, 0.0)
            braking = m.axle_torque(speed, accel, s.grade) < 0.0  # (not at rest: a low SOC may want it charging there)
            switch = not np.isfinite(j_on) or (np.isfinite(j_off) and (
                braking or self._advantage_j >= self.stop_penalty_g * self._g_to_j))
        else:
            self._advantage_j = max(self._advantage_j + (j_off - j_on) * self.dt, 0.0)
            switch = not np.isfinite(j_off) or (np.isfinite(j_on) and
                                                self._advantage_j >= self.start_penalty_g * self._g_to_j)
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
