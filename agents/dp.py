"""Dynamic programming: the deterministic global optimum of a known cycle, and its replay.

State: SOC on a grid and the engine on or off (a start costs ``start_cost_g``); controls: engine off (EV), or an engine power request in power-split or
parallel mode (the ECMS candidate set); stage cost: fuel over the control step from the
vehicle's quasi-static model (``hev_env.control.quasi_static``); final SOC equal to the initial
(a penalty of ``final_soc_penalty_kg`` per unit of SOC off, far above what the SOC is worth in
fuel). Backward recursion with linear interpolation of the cost-to-go between grid points,
vectorised over SOC x controls per step, then a forward pass from the initial SOC that picks the
best control at the actual SOC. The controller ``"dp"`` solves this for the cycle it is reset on
and replays the plan in the full plant; the gap between the plan's predicted fuel and the replay
is the quasi-static model's error.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from hev_env.control import SupervisoryCommand, SupervisoryController, SupervisoryInput
from hev_env.control.quasi_static import QuasiStaticModel


@dataclass
class DPGrid:
    soc_min: float = 0.40
    soc_max: float = 0.80
    soc_step: float = 0.002
    power_levels: int = 24
    engine_min_power_w: float = 4000.0
    final_soc_penalty_kg: float = 5.0
    start_cost_g: float = 0.7  # fuel-equivalent of an engine start: spin-up energy (~5 kJ) and its fuel


@dataclass
class DPSolution:
    power_w: np.ndarray  # the plan, one command per control step
    parallel: np.ndarray
    soc: np.ndarray  # planned SOC at the start of each step, and at the end
    fuel_kg: float  # planned fuel (quasi-static)
    grid: DPGrid
    n_soc: int
    n_controls: int
    solve_time_s: float


def solve(vehicle, cycle, control_dt_s: float = 1.0, soc_initial: float = 0.6, grid: DPGrid | None = None) -> DPSolution:
    grid = grid or DPGrid()
    start = time.perf_counter()
    model = QuasiStaticModel(vehicle)
    levels = np.linspace(grid.engine_min_power_w, model.line.max_power_w, grid.power_levels)
    power = np.concatenate([[0.0], levels, levels if model.has_gen_brake else []])
    parallel = np.concatenate([np.zeros(levels.size + 1, bool), np.ones(levels.size if model.has_gen_brake else 0, bool)])
    soc = np.arange(grid.soc_min, grid.soc_max + 1e-12, grid.soc_step)
    n = int(np.ceil(cycle.duration_s / control_dt_s - 1e-9))
    t = np.arange(n + 1) * control_dt_s
    v = cycle.target_speed(t)
    g = np.interp(t, cycle.time_s, cycle.grade)
    bat = vehicle.battery
    dis = bat.discharge_power_max_w * np.interp(soc, bat.power_limit_vs_soc.x, bat.power_limit_vs_soc["discharge_factor"])
    chg = bat.charge_power_max_w * np.interp(soc, bat.power_limit_vs_soc.x, bat.power_limit_vs_soc["charge_factor"])

    # stage quantities per step and control (independent of SOC), then SOC-dependent transitions
    fuel = np.empty((n, power.size))
    p_batt = np.empty((n, power.size))
    feasible = np.empty((n, power.size), bool)
    braking = np.empty(n, bool)
    for k in range(n):
        accel = (v[k + 1] - v[k]) / control_dt_s
        ev = model.evaluate(0.5 * (v[k] + v[k + 1]), accel, 0.5 * (g[k] + g[k + 1]), power, parallel)
        fuel[k], p_batt[k], feasible[k] = ev.fuel_kg_s * control_dt_s, ev.battery_power_w, ev.feasible
        braking[k] = model.axle_torque(0.5 * (v[k] + v[k + 1]), accel) < 0

    def transition(k, soc_now):
        """Next SOC and feasibility for every control at the SOC(s) ``soc_now`` (column)."""
        pb = p_batt[k][None, :]
        lim_d = np.interp(soc_now, soc, dis)
        lim_c = np.interp(soc_now, soc, chg)
        if braking[k]:
            pb = np.maximum(pb, -lim_c)  # regeneration beyond the charge limit goes to the brakes
        rate, _ = model.soc_rate(soc_now, pb)
        ok = feasible[k][None, :] & (pb <= lim_d) & (pb >= -lim_c - 1.0)
        return soc_now + rate * control_dt_s, ok

    # state: (SOC, engine on) - an engine start costs start_cost_g, so the plan does not toggle it
    on_u = power > 0
    start_cost = grid.start_cost_g * 1e-3
    cost_to_go = np.empty((n + 1, soc.size, 2))
    cost_to_go[n] = (grid.final_soc_penalty_kg * np.abs(soc - soc_initial))[:, None]

    def stage(k, soc_now, engine_on):
        """Cost of every control from (soc_now column, engine_on) at step k, with the next SOC."""
        nxt, ok = transition(k, soc_now)
        inside = (nxt >= soc[0]) & (nxt <= soc[-1]) & ok
        future = np.where(on_u[None, :], np.interp(nxt, soc, cost_to_go[k + 1, :, 1]),
                          np.interp(nxt, soc, cost_to_go[k + 1, :, 0]))
        starts = on_u[None, :] & ~np.asarray(engine_on, bool).reshape(-1, 1)
        return np.where(inside, fuel[k][None, :] + future + start_cost * starts, np.inf), nxt

    for k in range(n - 1, -1, -1):
        for e in (0, 1):
            total, _ = stage(k, soc[:, None], np.full(soc.size, bool(e)))
            cost_to_go[k, :, e] = total.min(axis=1)

    plan_u = np.empty(n, int)
    plan_soc = np.empty(n + 1)
    plan_soc[0] = soc_initial
    planned_fuel = 0.0
    engine = False
    for k in range(n):
        total, nxt = stage(k, np.array([[plan_soc[k]]]), np.array([engine]))
        u = int(np.argmin(total[0])) if np.isfinite(total[0]).any() else int(np.argmax(power * ~parallel))
        plan_u[k], plan_soc[k + 1] = u, nxt[0, u]
        planned_fuel += fuel[k, u] + (start_cost if (on_u[u] and not engine) else 0.0)
        engine = bool(on_u[u])
    return DPSolution(power[plan_u], parallel[plan_u], plan_soc, planned_fuel, grid, soc.size, power.size,
                      time.perf_counter() - start)


class DynamicProgramming(SupervisoryController):
    """Solves the cycle it is reset on, then replays the plan step by step.

    With ``soc_tracking_gain_w`` > 0 (the default) a running engine's power request is corrected
    by ``gain * (planned SOC - actual SOC)``, so that the replay follows the plan's SOC path
    despite the quasi-static model's error and ends charge-sustaining; 0 replays the plan as is.
    """

    name = "dp"

    def __init__(self, grid: DPGrid | None = None, soc_initial: float | None = None,
                 soc_tracking_gain_w: float = 300000.0):
        self.grid = grid or DPGrid()
        self.soc_initial = soc_initial
        self.gain = soc_tracking_gain_w
        self.solution: DPSolution | None = None

    def reset(self, vehicle, cycle, control_dt_s: float) -> None:
        self._pending = (vehicle, cycle, control_dt_s)
        self.solution = None
        self.k = 0

    def act(self, s: SupervisoryInput) -> SupervisoryCommand:
        if self.solution is None:  # solved at the first step, from the SOC the run starts at
            vehicle, cycle, dt = self._pending
            soc0 = s.soc if self.soc_initial is None else self.soc_initial
            self.solution = solve(vehicle, cycle, dt, soc0, self.grid)
        sol = self.solution
        k = min(self.k, sol.power_w.size - 1)
        self.k += 1
        power = float(sol.power_w[k])
        if power > 0.0 and self.gain > 0.0:
            power = max(power + self.gain * (sol.soc[k] - s.soc), self.grid.engine_min_power_w)
        return SupervisoryCommand(power, bool(sol.parallel[k]))
