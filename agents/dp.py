"""Dynamic programming: the least-fuel supervisory policy for a known cycle, in the full plant.

State: the SOC on a grid and the engine's state (off, running in power-split mode, running in
parallel mode: a start and the generator brake's engagement each cost a transient) and, over the
first steps from a cold engine (the warm-up phase, while the low-level control may still hold
the engine on), the engine's temperature on a few points up to the hold's threshold; controls:
engine off (EV) or an engine power request in power-split or parallel mode (the ECMS candidate
set, ``CandidateSet``); stage cost: the fuel of the control step; the final SOC on its target (a
penalty of ``final_soc_penalty_kg`` per unit of SOC off, far above what the SOC is worth in fuel,
so the plan ends on it to within the grid). The stages come from the quasi-static model corrected
by what replays in the plant measured (``dp_stages``): solve, replay the policy in the plant,
correct the stages with the replay's residuals, solve again, until the plan's fuel and final SOC
agree with its replay to within ``fuel_tolerance`` and ``soc_tolerance`` (or ``max_iterations``).
The answer is the policy of the best replay (the least fuel, a miss of the final SOC priced at the
cost-to-go's slope) among those that agree with their plan within 0.5 % and 0.005 SOC (the best
of all if none does): every replay is a run of the full plant, so the DP's figure is one the
plant achieved, and an iteration that strays never makes it worse.

The solve is a backward recursion with linear interpolation of the cost-to-go between SOC grid
points (bilinear in SOC and temperature in the warm-up phase), compiled (``dp_kernel``), the SOC
points of each step shared among the cores. The policy - the plan and the replays - picks, at
each step, the control of least stage cost plus cost-to-go at the actual SOC and engine state
(and, in the warm-up phase, the engine's temperature and whether it is held on; closed loop: a
replay that strays from the plan's SOC path is steered back by the cost-to-go). The controller ``"dp"`` solves for the cycle it is
reset on, from the state the run starts in, then drives by the chosen policy.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np

from hev_env.control import SupervisoryCommand, accounting, SupervisoryController, SupervisoryInput
from hev_env.schema import non_negative, number, positive
from hev_env.simulation import DriveSession

from .config import Configured, load_agent_config
from .dp_kernel import backward_kernel, backward_warm_kernel, uniform_point
from .dp_stages import OFF, ReplayLog, StageModel, engine_state


AGREEMENT_FUEL, AGREEMENT_SOC = 0.005, 0.005  # a plan the plant confirmed: within this of its replay


@dataclass(frozen=True, kw_only=True)
class DPConfig:
    """The grid, the terminal cost and the plant iterations (``dp.yaml``)."""

    soc_min: float = number(0.0, 1.0, default=0.40)
    soc_max: float = number(0.0, 1.0, default=0.80)
    soc_step: float = number(1e-4, 0.1, default=0.001)
    power_levels: int = number(2, 200, integer=True, default=48)
    candidate_min_power_w: float = non_negative(4000.0)
    final_soc_penalty_kg: float = positive(5.0)
    start_cost_g: float = non_negative(0.7)
    min_iterations: int = number(1, 20, integer=True, default=3)
    max_iterations: int = number(1, 30, integer=True, default=10)
    fuel_tolerance: float = number(0.0, 0.1, default=0.003)
    soc_tolerance: float = number(0.0, 0.1, default=0.003)
    warm_up_temp_step_k: float = number(0.0, 50.0, default=3.0)
    smoothing_g: float = non_negative(0.01)
    smoothing_iterations: int = number(0, 10, integer=True, default=3)

    def check_consistency(self):
        if not self.soc_min + 2 * self.soc_step <= self.soc_max:
            return ("soc_min", self.soc_min, f"expected soc_min + 2 soc_step <= soc_max ({self.soc_max:g})")
        if self.min_iterations > self.max_iterations:
            return ("min_iterations", self.min_iterations, f"expected at most max_iterations ({self.max_iterations})")
        return None


def load_dp_config(source: str | Path | Mapping | None = None, overrides: Mapping | None = None) -> DPConfig:
    return load_agent_config(DPConfig, "dp.yaml", source, overrides)


@dataclass
class Iteration:
    """One solve and its replay: the plan's predicted fuel and final SOC against the plant's."""

    planned_fuel_kg: float
    planned_soc_final: float
    replay_fuel_kg: float
    replay_soc_final: float
    solve_time_s: float
    replay_time_s: float
    smoothing_kg: float = 0.0  # the policy's near-tie band (DPSolution.smoothing_kg)
    solved: bool = True  # a backward pass before the plan (the first smoothed round has none)

    @property
    def fuel_gap(self) -> float:
        """(replay - plan) / replay."""
        return (self.replay_fuel_kg - self.planned_fuel_kg) / max(self.replay_fuel_kg, 1e-12)

    @property
    def soc_gap(self) -> float:
        return self.replay_soc_final - self.planned_soc_final


@dataclass
class DPSolution:
    stages: StageModel  # the chosen policy's stages
    cost_to_go: np.ndarray | None  # (steps + 1, SOC grid, engine state) [kg]; NaN before warm_steps (warm_cost_to_go's)
    soc_initial: float
    plan: ReplayLog | None  # the policy run on the corrected stages from the initial SOC
    replay: ReplayLog | None  # the policy's replay in the plant (None: not replayed)
    iterations: list[Iteration] = field(default_factory=list)
    chosen_index: int = 0  # the iteration whose policy this is: the best replay, priced to the target
    run: tuple = ()  # (control step [s], engine and ambient temperature [deg C]) the replays ran with
    learning: tuple = ()  # (stages, replay): the latest stages and the replay they have yet to learn (after a
    # smoothing phase, that phase's: the best plain iteration's stages and what the smoothed replays taught them)
    warm_cost_to_go: np.ndarray | None = None  # (warm-up steps + 1, SOC grid, engine state, temperature point) [kg]
    smoothing_kg: float = 0.0  # near-ties within this of the best go to the power of the step before (DPConfig.smoothing_g)

    @property
    def chosen(self) -> Iteration:
        """The plan and replay of the policy this solution holds."""
        return self.iterations[self.chosen_index]

    @property
    def solve_time_s(self) -> float:
        """Solves and replays, all iterations of this solution."""
        return sum(i.solve_time_s + i.replay_time_s for i in self.iterations)

    def marginal_fuel_kg_per_soc(self) -> float:
        """What one more unit of final SOC costs in fuel [kg], from the slope of the cost-to-go
        at the initial state (the fuel one more unit of initial SOC saves); the SOC correction's
        rate where the slope is not defined (the grid's edge)."""
        soc = self.stages.soc_grid
        j0 = self.cost_to_go[0, :, 0] if self.warm_cost_to_go is None else self.warm_cost_to_go[0, :, 0, 0]
        i = int(np.clip(np.argmin(np.abs(soc - self.soc_initial)), 1, soc.size - 2))
        lo, hi = i - 1, i + 1  # a central difference about the nearest grid point
        if np.isfinite(j0[lo]) and np.isfinite(j0[hi]) and j0[lo] > j0[hi]:
            return float((j0[lo] - j0[hi]) / (soc[hi] - soc[lo]))
        m = self.stages.model
        ocv = float(m.battery_tables(self.soc_initial)[0])
        return accounting.fuel_equivalent_kg(m.vehicle, m.capacity_ah * 3600.0 * ocv)

    def fuel_to(self, target_soc: float) -> float:
        """The replay's fuel [kg] priced to end at ``target_soc``: a miss is bought (or sold) at
        the cost-to-go's slope, so that replays a little off their target compare."""
        return fuel_priced_to(self.replay.total_fuel_kg, self.replay.soc[-1], target_soc,
                              self.marginal_fuel_kg_per_soc())

    def choose(self, k: int, soc: float, state: int, engine_temp_c: float = np.nan, held: bool = False,
               previous: int = -1) -> int:
        """The policy: the control of least stage cost plus cost-to-go at (``soc``, engine
        ``state``; in the warm-up phase, the engine at ``engine_temp_c``, ``held`` on or not),
        near-ties going to the control nearest ``previous``, the step before's (-1: none)."""
        return choose(self, k, soc, state, engine_temp_c, held, previous)[0]

    def equivalence_factor(self, k: int, soc: float, half_width: float = 0.01, engine_temp_c: float = np.nan,
                           held: bool = False) -> float:
        """ECMS's equivalence factor that the optimum implies for step ``k`` at ``soc``: the fuel
        [J] that one more joule of battery chemical energy after the step saves over the rest of
        the cycle (Pontryagin's costate, from the slope of the cost-to-go over
        ``soc +- half_width``, the lower envelope over engine states; in the warm-up phase, with
        the engine at ``engine_temp_c`` and ``held`` on, or released); NaN where the slope is not
        defined (beyond the grid's reach)."""
        soc_grid, k_next = self.stages.soc_grid, min(k + 1, self.stages.n)
        if self.warm_cost_to_go is not None and k_next <= self.stages.warm_steps:
            warm = self.warm_cost_to_go[k_next].min(axis=1)  # (S, NT)
            if held:  # between the temperature points as the recursion interpolates
                j, w = uniform_point(self.stages.warm_temp_grid_c, float(engine_temp_c))
                after = warm[:, j] * (1.0 - w) + warm[:, j + 1] * w
            else:
                after = warm[:, -1]
        else:
            after = self.cost_to_go[k_next].min(axis=1)  # [kg] over the SOC grid
        lo, hi = soc - half_width, soc + half_width
        if lo < soc_grid[0] or hi > soc_grid[-1]:
            return float("nan")
        j_lo, j_hi = np.interp([lo, hi], soc_grid, after)
        if not (np.isfinite(j_lo) and np.isfinite(j_hi)):
            return float("nan")
        m = self.stages.model
        kg_per_soc = (j_lo - j_hi) / (hi - lo)
        chemical_j_per_soc = m.capacity_ah * 3600.0 * float(m.battery_tables(soc)[0])
        return float(kg_per_soc * m.lhv / chemical_j_per_soc)


def fuel_priced_to(fuel_kg: float, soc_final: float, target_soc: float, kg_per_soc: float) -> float:
    """Fuel that ended at ``soc_final``, priced to ``target_soc``: more fuel for a shortfall."""
    return fuel_kg + kg_per_soc * (target_soc - soc_final)


def backward(stages: StageModel, soc_final: float, penalty_kg: float) -> tuple[np.ndarray, np.ndarray | None]:
    """The cost-to-go [kg] on the grid to end at ``soc_final``: (steps + 1, SOC, engine state),
    and over the warm-up phase (warm-up steps + 1, SOC, engine state, temperature point; None:
    no warm-up phase), from the first's at the phase's end; the first is NaN before that end,
    where the second stands in for it."""
    soc, n, size = stages.soc_grid, stages.n, stages.candidates.size
    warm = stages.warm_tables()
    k_warm = 0 if warm is None else stages.warm_steps
    cost_to_go = np.full((n + 1, soc.size, 3), np.nan)  # (NaN over the warm-up phase: its own table's)
    cost_to_go[n] = (penalty_kg * np.abs(soc - soc_final))[:, None]
    scratch = (soc.size, 3, size)
    backward_kernel(stages.tables(), cost_to_go, k_warm, np.empty(scratch), np.empty(scratch), np.empty(scratch),
                    np.empty((soc.size, size), np.bool_), np.empty((soc.size, size), np.bool_))
    if warm is None:
        return cost_to_go, None
    warm_cost = np.empty((k_warm + 1, soc.size, 3, warm.temp_grid_k.size))
    warm_cost[k_warm] = cost_to_go[k_warm][:, :, None]  # (every plan's hold is over by then)
    points = (warm.temp_grid_k.size, 3, size)
    backward_warm_kernel(stages.tables(), warm, stages.thermal, warm_cost, np.empty(scratch), np.empty(scratch),
                         np.empty((soc.size, size), np.bool_), np.empty((soc.size, size), np.bool_), np.empty(points),
                         np.empty(points), np.empty(points, np.int64), np.empty(points),
                         np.empty((warm.temp_grid_k.size, size), np.bool_), np.empty(scratch, np.int64), np.empty(scratch))
    return cost_to_go, warm_cost


def choose(solution: DPSolution, k: int, soc: float, state: int, engine_temp_c: float = np.nan,
           held: bool = False, previous: int = -1) -> tuple[int, float, float, float]:
    """The policy at step ``k``: (control, its fuel [kg], the next SOC, the next engine
    temperature [deg C] in the warm-up phase while held, else NaN) of least fuel plus cost-to-go;
    off the grid's reach, the least fuel that meets the limits, and with none, the most the engine
    gives in power-split mode.

    With ``solution.smoothing_kg`` > 0 and the step before's control ``previous``, the controls
    within that much of the least total tie, and the tie goes to the one in the same mode whose
    engine power is nearest the previous one's (after engine off, a tying engine-off control
    keeps it off): the quasi-static stages cannot see what a jump
    of the engine's power costs in the plant (the engine's speed swings with it), so a plan free
    to alternate between nearly equal powers does, and loses in the replay."""
    stages, e = solution.stages, int(state)
    temp_next = np.nan
    if solution.warm_cost_to_go is not None and k < stages.warm_steps:
        fuel, nxt, temps, total, ok = stages.warm_stage(k, soc, engine_temp_c, held, solution.warm_cost_to_go[k + 1])
    else:
        fuel, nxt, total, ok = stages.stage(k, soc, solution.cost_to_go[k + 1])
        temps = None
    if np.isfinite(total[e]).any():
        u = int(np.argmin(total[e]))
        if solution.smoothing_kg > 0.0 and previous >= 0:
            u = _nearest_tie(stages.candidates, total[e], u, previous, solution.smoothing_kg)
    elif ok.any():
        u = int(np.argmin(np.where(ok, fuel[e], np.inf)))
    else:
        c = stages.candidates
        u = int(np.argmax(np.where(c.parallel, -1.0, c.power_w)))
    if temps is not None and held:
        temp_next = float(temps[e, u])
    return u, float(fuel[e, u]), float(nxt[e, u]), temp_next


def _nearest_tie(candidates, total: np.ndarray, best: int, previous: int, band_kg: float) -> int:
    """Of the controls within ``band_kg`` of ``total[best]``, the one in ``previous``'s mode whose
    engine power is nearest its power (``best`` if none is in that mode)."""
    tie = (total <= total[best] + band_kg) & (candidates.parallel == candidates.parallel[previous])
    if not tie.any():
        return best
    distance = np.where(tie, np.abs(candidates.power_w - candidates.power_w[previous]), np.inf)
    return int(np.argmin(distance))


def plan(solution: DPSolution, soc_initial: float) -> ReplayLog:
    """The policy run on the corrected model from ``soc_initial`` with the engine off (and, in
    the warm-up phase, its temperature by the model, held on below the threshold)."""
    stages, n = solution.stages, solution.stages.n
    control, state, soc, fuel = np.empty(n, int), np.empty(n, int), np.empty(n + 1), np.empty(n)
    temp, held, battery_c = stages.engine_temp_c.copy(), stages.held_on.copy(), stages.battery_temp_c.copy()
    soc[0], now = soc_initial, OFF
    grid_c = stages.warm_temp_grid_c
    t_now, holding = (grid_c[0], True) if grid_c is not None else (np.nan, False)
    for k in range(n):
        if k < stages.warm_steps:
            temp[k], held[k] = (t_now, holding) if holding else (max(temp[k], grid_c[-1]), False)
        control[k], fuel[k], soc[k + 1], t_next = choose(solution, k, soc[k], now, t_now, holding,
                                                         control[k - 1] if k else -1)
        if holding:
            t_now = t_next
            holding = t_now < grid_c[-1]
        state[k] = now
        now = int(stages.state_after[control[k]])
    return ReplayLog(control, state, soc, fuel, temp, held, battery_c)


def replay(solution: DPSolution, session: DriveSession) -> ReplayLog:
    """The policy driven in the plant (``session``, fresh): what it did per step."""
    stages, n = solution.stages, solution.stages.n
    control, state, soc, fuel = np.empty(n, int), np.empty(n, int), np.empty(n + 1), np.empty(n)
    temp, warm_up, battery_c = np.empty(n), np.empty(n, bool), np.empty(n)
    last_parallel, u = False, -1
    for k in range(n):
        s = session.inputs()
        state[k] = engine_state(s.engine_on, last_parallel)
        u = solution.choose(k, s.soc, state[k], s.engine_temp_c, s.warm_up, u)
        record = session.step(*stages.candidates.command(u))
        last_parallel = bool(stages.candidates.parallel[u])
        control[k], soc[k], fuel[k], temp[k], warm_up[k] = u, s.soc, record.fuel_kg, s.engine_temp_c, s.warm_up
        battery_c[k] = s.battery_temp_c
    soc[n] = session.inputs().soc
    return ReplayLog(control, state, soc, fuel, temp, warm_up, battery_c)


def solve(vehicle, cycle, control_dt_s: float = 1.0, soc_initial: float = 0.6, grid: DPConfig | None = None, *,
          engine_temp_c: float | None = None, ambient_temp_c: float = 25.0, soc_final: float | None = None,
          iterate: bool = True, start_from: DPSolution | None = None, plan_engine_warm: bool = False) -> DPSolution:
    """The least-fuel policy over ``cycle`` from ``soc_initial`` to ``soc_final`` (default: the
    initial, charge-sustaining), the engine starting at ``engine_temp_c`` (default: the ambient,
    or warm on a cycle that starts warm).

    ``iterate`` replays each solve in the plant and corrects the stages until plan and replay
    agree (``DPConfig``: at least ``min_iterations``, at most ``max_iterations`` solves), then
    (``smoothing_iterations`` > 0) drives the best of them again ``smoothing_iterations`` times
    with near-ties broken towards the step before's engine power (``choose``), the first round
    on its own stages, each later one after learning the round before; the answer is the best
    confirmed replay of all. Without ``iterate``, the quasi-static model's plan as it is. ``start_from`` (a solution on the same cycle and
    control step, e.g. to another final SOC) starts from the corrections its replays taught it
    (``DPSolution.learning``: after a smoothing phase, that phase's), from its temperatures (``engine_temp_c``, if given, must be its own) and with its policy's
    smoothing (``DPSolution.smoothing_kg``) throughout, without a smoothing phase of its own. ``plan_engine_warm`` prices every stage with a warm
    engine and leaves the warm-up's temperature out of the state (a study of what the engine's
    temperature is worth: ``scripts/dp_report.py``).

    From a cold engine the first steps are a warm-up phase (``dp_stages``): while the low-level
    control may still hold the engine on, its temperature is a state of the recursion on points
    ``warm_up_temp_step_k`` apart (``DPConfig``), so that the plan weighs warming the engine
    sooner (and being free to stop it sooner) against the fuel that costs."""
    grid = grid or load_dp_config()
    latest = None
    if start_from is not None:
        dt, engine0, ambient0 = start_from.run
        other = start_from.stages.cycle
        if abs(dt - control_dt_s) > 1e-12 or other.name != cycle.name or other.duration_s != cycle.duration_s:
            raise ValueError("solve(start_from=...): the solution is for another cycle or control step")
        if engine_temp_c is not None and abs(engine_temp_c - engine0) > 1e-9:
            raise ValueError("solve(start_from=...): the solution starts from another engine temperature")
        engine_temp_c, ambient_temp_c = engine0, ambient0
        stages, latest = start_from.learning
        stages = stages.copy()
    else:
        engine_temp_c = _initial_engine_c(vehicle, cycle, engine_temp_c, ambient_temp_c)
        soc = np.arange(grid.soc_min, grid.soc_max + 1e-12, grid.soc_step)
        stages = StageModel(vehicle, cycle, control_dt_s, grid.power_levels, grid.candidate_min_power_w, soc,
                            engine_temp_c, ambient_temp_c, grid.start_cost_g * 1e-3, plan_engine_warm,
                            grid.warm_up_temp_step_k)
    target = soc_initial if soc_final is None else float(soc_final)
    solution = DPSolution(stages, None, soc_initial, None, None, [], run=(control_dt_s, engine_temp_c, ambient_temp_c),
                          smoothing_kg=0.0 if start_from is None else start_from.smoothing_kg)

    def new_session():
        return DriveSession(vehicle, cycle, control_dt_s=control_dt_s, soc_initial=soc_initial,
                            ambient_temp_c=ambient_temp_c, engine_temp_c=engine_temp_c)

    best = None  # (score, stages, cost-to-go, warm cost-to-go, plan, replay, iteration, smoothing) of the best replay

    def iteration(resolve: bool) -> Iteration:
        """With ``resolve``, learn the latest replay (if any) and solve again; then plan, replay
        and keep the policy if it is the best so far."""
        nonlocal latest, best
        start = time.perf_counter()
        if resolve:
            if latest is not None:
                stages.learn(latest)
            solution.cost_to_go, solution.warm_cost_to_go = backward(stages, target, grid.final_soc_penalty_kg)
        solution.plan = plan(solution, soc_initial)
        solve_s = time.perf_counter() - start
        if not iterate:
            it = Iteration(solution.plan.total_fuel_kg, solution.plan.soc[-1], np.nan, np.nan, solve_s, 0.0,
                           solution.smoothing_kg, resolve)
            solution.iterations.append(it)
            return it
        start = time.perf_counter()
        solution.replay = latest = replay(solution, new_session())
        it = Iteration(solution.plan.total_fuel_kg, solution.plan.soc[-1], latest.total_fuel_kg, latest.soc[-1],
                       solve_s, time.perf_counter() - start, solution.smoothing_kg, resolve)
        solution.iterations.append(it)
        score = _score(solution, it, target)
        if best is None or score < best[0]:
            best = (score, stages.copy(), solution.cost_to_go, solution.warm_cost_to_go, solution.plan, latest,
                    len(solution.iterations) - 1, solution.smoothing_kg)
        return it

    for i in range(grid.max_iterations if iterate else 1):
        it = iteration(resolve=True)
        if not iterate or (i + 1 >= grid.min_iterations and abs(it.fuel_gap) <= grid.fuel_tolerance
                           and abs(it.soc_gap) <= grid.soc_tolerance):
            break
    if iterate and start_from is None and grid.smoothing_g > 0.0 and grid.smoothing_iterations:
        # the same stages, the policy smoothed (choose: near-ties to the power of the step before),
        # from the best plain policy: first as solved, then learning the smoothed replays
        _, stages, solution.cost_to_go, solution.warm_cost_to_go = best[:4]
        solution.stages = stages = stages.copy()
        solution.smoothing_kg = grid.smoothing_g * 1e-3
        for j in range(grid.smoothing_iterations):
            iteration(resolve=j > 0)
    solution.learning = (stages, latest)
    if best is not None:
        (_, solution.stages, solution.cost_to_go, solution.warm_cost_to_go, solution.plan, solution.replay,
         solution.chosen_index, solution.smoothing_kg) = best
    return solution


def _score(solution: DPSolution, it: Iteration, target: float) -> tuple[bool, float]:
    """How a replay ranks: the replays are real runs of the plant, the answer is the best of them
    (its fuel, a miss of the target priced at the cost-to-go's slope) among those whose plan the
    plant confirmed (the plan stays a prediction to trust)."""
    agrees = abs(it.fuel_gap) <= AGREEMENT_FUEL and abs(it.soc_gap) <= AGREEMENT_SOC
    return not agrees, fuel_priced_to(it.replay_fuel_kg, it.replay_soc_final, target, solution.marginal_fuel_kg_per_soc())


def _initial_engine_c(vehicle, cycle, engine_temp_c: float | None, ambient_temp_c: float) -> float:
    """The engine's temperature at the start: as given, or warm on a cycle that starts warm, else the ambient."""
    if engine_temp_c is not None:
        return engine_temp_c
    return _warm_c(vehicle) if cycle.warm_start else ambient_temp_c


def _warm_c(vehicle) -> float:
    th = vehicle.engine.thermal
    return 90.0 if th is None else th.warm_temp_c


class DynamicProgramming(Configured, SupervisoryController):
    """Solves the cycle it is reset on at its first step (from the SOC and temperatures the run
    starts at), then drives by the solved policy. ``config``: a :class:`DPConfig`, a mapping or a
    YAML file of its keys (default ``dp.yaml``); ``soc_initial`` overrides the SOC the plan
    starts from (default: the run's)."""

    name = "dp"
    config_class, shipped = DPConfig, "dp.yaml"

    def __init__(self, config: DPConfig | str | Path | Mapping | None = None, soc_initial: float | None = None):
        super().__init__(config)
        self.soc_initial = soc_initial
        self.solution: DPSolution | None = None

    def reset(self, vehicle, cycle, control_dt_s: float) -> None:
        self._pending = (vehicle, cycle, control_dt_s)
        self.solution = None
        self.k = 0
        self._last_parallel, self._last_u = False, -1

    def solved(self, s: SupervisoryInput) -> DPSolution:
        """The solution for the cycle it was reset on, solved from ``s`` (the run's first input)
        the first time it is asked for."""
        if self.solution is None:  # (the battery starts at the ambient temperature)
            vehicle, cycle, dt = self._pending
            soc0 = s.soc if self.soc_initial is None else self.soc_initial
            self.solution = solve(vehicle, cycle, dt, soc0, self.config, engine_temp_c=s.engine_temp_c,
                                  ambient_temp_c=s.battery_temp_c)
        return self.solution

    def act(self, s: SupervisoryInput) -> SupervisoryCommand:
        sol = self.solved(s)
        k = min(self.k, sol.stages.n - 1)
        self.k += 1
        u = sol.choose(k, s.soc, engine_state(s.engine_on, self._last_parallel), s.engine_temp_c, s.warm_up,
                       self._last_u)
        self._last_parallel, self._last_u = bool(sol.stages.candidates.parallel[u]), u
        return sol.stages.candidates.command(u)
