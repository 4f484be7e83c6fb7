"""The dynamic programme's stages on one cycle: what each control costs at each step, from the
quasi-static model, corrected by what replays in the full plant measured.

A stage is one control step ``k`` and one candidate control ``u`` (engine off, or an engine power
in power-split or parallel mode, ``CandidateSet``) taken from an engine state (off, running in
power-split mode, running in parallel mode with the generator brake locked). Its
fuel and its SOC change come from the quasi-static model (``hev_env.control.quasi_static``), with
the engine at the temperature the last replay measured at that step (a cold engine's extra
friction costs fuel), and the battery's current from its terminal power at the SOC, with its OCV,
resistance and limits at the battery temperature the last replay measured there (the ambient
before any: a warmer pack's lower resistance makes electric driving cheaper). What the
quasi-static model cannot see - an engine start's crank energy and the time it burns nothing, the
engine's speed transients, the driver's lag, the battery's RC branch - is learnt
from the replays: after each one, every step's measured fuel and SOC change, less the model's for
the control played, is kept as a correction of that step for the transition class played (from
one engine state to another: a start, a stop, the generator brake's engagement and release each
have their own transient). A class not yet played at a step takes the mean correction
of that class over the steps where it was (a transition's: never better than its prior). Plan and
replay then agree on the controls played,
and the next solve prices the others with the nearest measurement the plant gave.

From a cold engine the first ``warm_steps`` steps are the warm-up phase: the engine's temperature
is a state there, on a few points from the start's temperature to the threshold below which the
low-level control holds the engine on (the last point: released, the hold over). A held stage's
fuel is the model's with the engine at that temperature, engine off is not allowed, and its next
temperature is the plant's lumped thermal model's (docs/model.md §2.4) with the stage's fuel:
so the plan weighs warming the engine sooner, and being free to stop it sooner, against the
fuel that costs. Once released, or after the phase, the engine is priced at the temperature the
last replay measured, as above.
"""

from __future__ import annotations

import copy
from typing import NamedTuple

import numpy as np

from hev_env.control import CandidateSet
from hev_env.control.quasi_static import QuasiStaticModel
from hev_env.control.warm_up import warm_up_duration_s, warm_up_temperatures_c
from hev_env.errors import ConfigError
from hev_env.units import KELVIN

from .dp_kernel import Tables, WarmTables, soc_cap, stage_totals, warm_reach, warm_stage_totals

OFF, SPLIT, PARALLEL = 0, 1, 2  # engine states: stopped, running in power-split mode, in parallel mode
# transition class = 3 * state before + state after: each has its own transient (a start's crank,
# the generator brake's engagement with the engine pulled to the locked speed, its release)
CLASS_NAMES = ("ev", "start", "start_parallel", "stop", "run", "engage", "stop_parallel", "release", "run_parallel")
START, START_PARALLEL = CLASS_NAMES.index("start"), CLASS_NAMES.index("start_parallel")
# Where a class was not played, the mean of where it was stands in. A transition's residual
# depends on its context (a start at a launch moves fuel into the next steps; one at a cruise does
# not), so its mean is never taken better than its prior (a start costs start_cost_g, a stop
# nothing, neither gains charge): the plain mean of four starts and one stop, applied everywhere,
# once made a plan stop and restart the engine 279 times to harvest it.
STEADY = tuple(CLASS_NAMES.index(name) for name in ("ev", "run", "run_parallel"))  # the classes that do not switch
DAMPING = 0.5


def transition_class(state_before, state_after):
    """The index into ``CLASS_NAMES`` of each step (arrays broadcast)."""
    return 3 * np.asarray(state_before, int) + np.asarray(state_after, int)


def engine_state(engine_on: bool, last_parallel: bool) -> int:
    """OFF, SPLIT or PARALLEL: a running engine is in the mode its last command asked for."""
    return (PARALLEL if last_parallel else SPLIT) if engine_on else OFF


class ReplayLog(NamedTuple):
    """What one replay in the plant did, per control step."""

    control: np.ndarray  # candidate index commanded
    state: np.ndarray  # the engine state before the step (OFF, SPLIT, PARALLEL)
    soc: np.ndarray  # SOC before each step, and at the end (n + 1)
    fuel_kg: np.ndarray
    engine_temp_c: np.ndarray  # before each step
    warm_up: np.ndarray  # the low-level control held the engine on to warm it
    battery_temp_c: np.ndarray  # before each step

    @property
    def total_fuel_kg(self) -> float:
        return float(self.fuel_kg.sum())


class StageModel:
    """Fuel, battery power and feasibility per step and candidate, and the corrections replays
    measured (see the module docstring). ``soc_grid`` is the DP's SOC grid."""

    def __init__(self, vehicle, cycle, control_dt_s: float, candidate_levels: int, candidate_min_power_w: float,
                 soc_grid: np.ndarray, engine_temp_c: float, ambient_temp_c: float, start_fuel_prior_kg: float,
                 plan_engine_warm: bool = False, warm_up_temp_step_k: float = 0.0):
        self.plan_engine_warm = plan_engine_warm  # a study's switch: price every step with a warm engine
        self.vehicle, self.cycle, self.dt = vehicle, cycle, float(control_dt_s)
        self.model = m = QuasiStaticModel(vehicle)
        self.candidates = CandidateSet.build(m.line.max_power_w, m.has_gen_brake, candidate_levels,
                                             candidate_min_power_w)
        self.on_u = self.candidates.engine_on
        self.state_after = np.where(self.on_u, np.where(self.candidates.parallel, PARALLEL, SPLIT), OFF)
        self.n = n = int(np.ceil(cycle.duration_s / control_dt_s - 1e-9))
        t = np.arange(n + 1) * control_dt_s
        v = cycle.target_speed(t)
        g = np.interp(t, cycle.time_s, cycle.grade)
        self.speed, self.accel, self.grade = 0.5 * (v[:-1] + v[1:]), np.diff(v) / control_dt_s, 0.5 * (g[:-1] + g[1:])
        self.soc_grid = soc_grid
        self.discharge_limit_w, self.charge_limit_w = m.power_limits(soc_grid)
        # before any replay: the engine warms as a controller that keeps it working would warm it
        wheel_w = np.array([max(m.tractive_power(s, a, gr), 0.0) for s, a, gr in zip(self.speed, self.accel, self.grade)])
        warm = 0.0 if vehicle.engine.thermal is None else vehicle.engine.thermal.warm_temp_c
        temps = warm_up_temperatures_c(vehicle, engine_temp_c, ambient_temp_c, wheel_w, self.dt)[:n] \
            if engine_temp_c < warm else np.full(n, engine_temp_c)
        held = t[:-1] < warm_up_duration_s(vehicle, engine_temp_c, ambient_temp_c, wheel_w, self.dt)
        self.fuel_corr_kg = np.zeros((n, len(CLASS_NAMES)))
        self.soc_corr = np.zeros((n, len(CLASS_NAMES)))
        self.measured = np.zeros((n, len(CLASS_NAMES)), bool)
        self.prior_fuel_kg = np.zeros(len(CLASS_NAMES))
        self.prior_fuel_kg[[START, START_PARALLEL]] = start_fuel_prior_kg  # until a replay measures what a start costs
        self.fuel_corr_kg[:] = self.prior_fuel_kg
        self._grid_battery = m.battery_tables(soc_grid)
        self._battery_at(np.full(n, float(ambient_temp_c)))  # (the plant's battery starts at the ambient)
        size = self.candidates.size
        self._fuel, self._next, self._total = np.empty((3, size)), np.empty((3, size)), np.empty((3, size))
        self._ok = np.empty(size, np.bool_)
        self._temp, self._within = np.empty((3, size)), np.empty(size, np.bool_)
        self._point, self._share, self._feasible = np.empty((3, size), np.int64), np.empty((3, size)), np.empty(size, np.bool_)
        self._soc_point, self._soc_share, self._best = np.empty((3, size), np.int64), np.empty((3, size)), np.empty(3)
        self._warm_up_phase(engine_temp_c, ambient_temp_c, 0.0 if plan_engine_warm else warm_up_temp_step_k)
        self._tabulate(temps, held)

    def _warm_up_phase(self, engine_temp_c: float, ambient_temp_c: float, step_k: float) -> None:
        """The warm-up phase's tables: its first ``warm_steps`` steps (how long the least heat
        the low-level control allows - the warm-up power at a standstill - takes to warm the
        engine to the hold's threshold, a quarter more for the model's error; none from a warm
        engine, without a thermal model, or with no ``step_k``), the engine's temperature a
        state on points evenly from the start's to the threshold, at most ``step_k`` apart (the
        last point: released), and the model's fuel and feasibility at each point."""
        vehicle, m, c = self.vehicle, self.model, self.candidates
        self.thermal = m.params.engine.thermal  # the lumped model's (engine_thermal.EngineThermalParams)
        threshold_c = vehicle.control.warm_up_engine_on_below_c
        cold = vehicle.engine.thermal is not None and step_k > 0.0 and engine_temp_c < threshold_c
        hold_s = warm_up_duration_s(vehicle, engine_temp_c, ambient_temp_c, None, self.dt) if cold else 0.0
        self.warm_steps = k_warm = min(self.n, int(np.ceil(1.25 * hold_s / self.dt))) if cold else 0
        if not k_warm:
            self._warm = None
            return
        points = max(int(np.ceil((threshold_c - engine_temp_c) / step_k - 1e-9)) + 1, 2)
        grid_k = np.linspace(engine_temp_c, threshold_c, points) + KELVIN
        fuel, feasible = np.empty((k_warm, points, c.size)), np.empty((k_warm, points, c.size), bool)
        for k in range(k_warm):
            for j, temp_k in enumerate(grid_k):
                ev = m.evaluate(self.speed[k], self.accel[k], self.grade[k], c.power_w, c.parallel, engine_temp_k=temp_k)
                fuel[k, j], feasible[k, j] = ev.fuel_kg_s * self.dt, ev.feasible
        # a held engine runs at least at the warm-up power: its heat is that power's (its fuel
        # and battery power stay the candidate's until a replay measures the difference)
        power_w = np.where(self.on_u, np.maximum(c.power_w, vehicle.control.warm_up_power_w), 0.0)
        self._warm = dict(fuel_kg=fuel, feasible=feasible, released_feasible=np.zeros((k_warm, c.size), bool),
                          reach=np.zeros((k_warm, 2), np.int64), temp_grid_k=grid_k, power_w=power_w,
                          lhv_j_per_kg=m.lhv, ambient_k=ambient_temp_c + KELVIN)

    @property
    def warm_temp_grid_c(self) -> np.ndarray | None:
        """The warm-up phase's temperature points [deg C] (None: no warm-up phase)."""
        return None if self._warm is None else self._warm["temp_grid_k"] - KELVIN

    def copy(self) -> "StageModel":
        """An independent copy of the tables and corrections (the model is shared)."""
        other = copy.copy(self)
        for name, value in vars(self).items():
            if isinstance(value, np.ndarray):
                setattr(other, name, value.copy())
        if self._warm is not None:
            other._warm = {key: (v.copy() if isinstance(v, np.ndarray) else v) for key, v in self._warm.items()}
        other._tables = other._warm_tables = None
        return other

    def _tabulate(self, engine_temp_c: np.ndarray, held_on: np.ndarray) -> None:
        """The model's fuel [kg per step], battery power [W] and feasibility per step and control."""
        m, c, n = self.model, self.candidates, self.n
        self._tables = self._warm_tables = None
        self.engine_temp_c, self.held_on = np.asarray(engine_temp_c, float), np.asarray(held_on, bool)
        self.fuel_kg = np.empty((n, c.size))
        self.battery_power_w = np.empty((n, c.size))
        self.feasible = np.empty((n, c.size), bool)
        for k in range(n):
            temp_k = None if self.plan_engine_warm else self.engine_temp_c[k] + KELVIN
            ev = m.evaluate(self.speed[k], self.accel[k], self.grade[k], c.power_w, c.parallel, engine_temp_k=temp_k)
            self.fuel_kg[k], self.battery_power_w[k], self.feasible[k] = ev.fuel_kg_s * self.dt, ev.battery_power_w, ev.feasible
        if self._warm is not None:  # released in the warm-up phase: the engine at the replay's temperature
            self._warm["released_feasible"] = self.feasible[:self.warm_steps].copy()
        self.feasible[self.held_on, ~self.on_u] = False  # the low-level control holds a cold engine on
        if not self.feasible.any(axis=1).all():
            self._cannot_follow(int(np.flatnonzero(~self.feasible.any(axis=1))[0]))

    def _battery_at(self, battery_temp_c: np.ndarray) -> None:
        """The battery's temperature per step, and its OCV offset and factors there."""
        self.battery_temp_c = np.asarray(battery_temp_c, float).copy()
        self._battery_terms = self.model.battery_temperature_terms(self.battery_temp_c)
        self._tables = self._warm_tables = None

    def _cannot_follow(self, k: int) -> None:
        m = self.model
        wheel_kw = m.tractive_power(self.speed[k], self.accel[k], self.grade[k]) / 1e3
        reason = "the engine is held on to warm up" if self.held_on[k] and wheel_kw < 0 else (
            f"it asks {wheel_kw:.0f} kW at the wheels ({self.speed[k]:.1f} m/s, {self.accel[k]:+.2f} m/s^2), "
            "more than the engine, the machines and the battery give together")
        raise ConfigError(f"dp: cycle {self.cycle.name!r} cannot be followed at t = {k * self.dt:g}-{(k + 1) * self.dt:g} s: "
                          f"{reason}; the DP plans only cycles the vehicle can drive")

    def tables(self) -> Tables:
        """The stage tables as the compiled kernels take them (``dp_kernel.Tables``)."""
        if self._tables is None:
            self._tables = Tables(self.fuel_kg, self.battery_power_w, self.feasible, self.fuel_corr_kg,
                                  self.soc_corr, self.state_after, self.soc_grid, *self._grid_battery,
                                  self.discharge_limit_w, self.charge_limit_w, self.model.capacity_ah,
                                  self.model.coulombic_efficiency, self.dt, self.full_soc, *self._battery_terms)
        return self._tables

    def warm_tables(self) -> WarmTables | None:
        """The warm-up phase's tables as the compiled kernels take them (None: no warm-up phase)."""
        if self._warm is None:
            return None
        if self._warm_tables is None:  # (after a replay's corrections: the reach anew)
            self._warm_tables = WarmTables(**self._warm)
            warm_reach(self.tables(), self._warm_tables, self.thermal, self._warm["reach"])
        return self._warm_tables

    @property
    def full_soc(self) -> float:
        """The grid's lowest SOC at which the battery takes no charge (inf: none)."""
        full = np.flatnonzero(self.charge_limit_w <= 0.0)
        return float(self.soc_grid[full[0]]) if full.size else np.inf

    def stage(self, k: int, soc: float, next_cost: np.ndarray):
        """Every control's stage from ``soc`` at step ``k`` from each engine state (rows OFF,
        SPLIT, PARALLEL): (fuel [kg], next SOC, fuel + cost-to-go ``next_cost``, within the
        limits); the arrays are scratch, overwritten by the next call."""
        stage_totals(self.tables(), next_cost, k, float(soc), self._fuel, self._next, self._total, self._ok, self._best,
                     self._within)
        return self._fuel, self._next, self._total, self._ok

    def warm_stage(self, k: int, soc: float, temp_c: float, held: bool, next_cost: np.ndarray):
        """:meth:`stage` for step ``k < warm_steps``, the engine at ``temp_c`` and, with
        ``held``, held on; ``next_cost`` (S, 3, NT); also the next temperature [deg C] (inf:
        released): (fuel, next SOC, next temperature, total, within the limits), scratch."""
        warm_stage_totals(self.tables(), self.warm_tables(), self.thermal, next_cost, k, float(soc), float(temp_c) + KELVIN,
                          bool(held), self._fuel, self._next, self._temp, self._total, self._ok, self._within,
                          self._point, self._share, self._feasible, self._soc_point, self._soc_share, self._best)
        return self._fuel, self._next, self._temp - KELVIN, self._total, self._ok

    def learn(self, log: ReplayLog) -> None:
        """Take a replay's temperatures and warm-up, and its residuals as the corrections (half
        way towards a new measurement of a stage measured before, so that plans that alternate
        settle)."""
        self._battery_at(log.battery_temp_c)
        self._tabulate(log.engine_temp_c, log.warm_up)
        cls = transition_class(log.state, self.state_after[log.control])
        dummy = np.zeros((self.soc_grid.size, 3))
        for k, (u, c) in enumerate(zip(log.control, cls)):
            e = int(log.state[k])
            fuel, nxt, _, _ = self.stage(k, log.soc[k], dummy)
            model_fuel = fuel[e, u] - self.fuel_corr_kg[k, c]
            model_dsoc = nxt[e, u] - self.soc_corr[k, c] - log.soc[k]
            w = DAMPING if self.measured[k, c] else 1.0
            self.fuel_corr_kg[k, c] += w * (log.fuel_kg[k] - model_fuel - self.fuel_corr_kg[k, c])
            if nxt[e, u] < soc_cap(self.tables(), k, float(log.soc[k])):  # (where capped, the model's change is unknown)
                self.soc_corr[k, c] += w * ((log.soc[k + 1] - log.soc[k]) - model_dsoc - self.soc_corr[k, c])
            self.measured[k, c] = True
        for c in range(len(CLASS_NAMES)):  # where a class was not played yet: its mean where it was ...
            seen = self.measured[:, c]
            if seen.any():
                fuel, soc = self.fuel_corr_kg[seen, c].mean(), self.soc_corr[seen, c].mean()
                if c not in STEADY:  # ... a transition's never better than its prior
                    fuel, soc = max(fuel, self.prior_fuel_kg[c]), min(soc, 0.0)
                self.fuel_corr_kg[~seen, c] = fuel
                self.soc_corr[~seen, c] = soc
