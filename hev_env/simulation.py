"""``simulate()``: a supervisory controller drives a vehicle over a cycle; a trace and metrics.

Data flow, one control step at a time: cycle -> driver -> supervisory command (the controller)
-> low-level control -> plant substeps (all compiled, in ``control.loop.drive``) -> a trace row.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Any, Callable, Mapping, NamedTuple

import numpy as np
import pandas as pd

from .control import accounting
from .control import layout as CL
from .control.drivability import drivability_metrics
from .control.low_level import warming_up
from .control.loop import _compiled_drive, build_control_params
from .control.registry import make_controller
from .control.supervisory import SupervisoryInput
from .cycles import Cycle, load_cycle
from .errors import ConfigError, PlantFault
from .params import DEFAULT_VEHICLE, Vehicle, load_vehicle
from .plant import layout as PL
from .plant.battery import power_limits
from .plant.engine import ENGINE_ON
from .plant.plant import DEFAULT_DT_S, Plant, fault_message
from .units import KELVIN, MPS_PER_MPH, RPM

MPH_60 = 60.0 * MPS_PER_MPH
MAX_CONTROL_DT_S = 60.0  # one compiled call per control step: Ctrl-C is honoured between them

TRACE_COLUMNS = {  # trace column: (row column, scale); the temperature's offset and the request are added after
    "time_s": ("time_s", 1.0),
    "target_speed_mps": ("target_speed_mps", 1.0),
    "speed_mps": ("speed_mps", 1.0),
    "accel_mps2": ("accel_mps2", 1.0),
    "distance_m": ("distance_m", 1.0),
    "accel_pedal": ("accel_pedal", 1.0),
    "brake_pedal": ("brake_pedal", 1.0),
    "wheel_torque_nm": ("wheel_torque_nm", 1.0),
    "wheel_torque_demand_nm": ("wheel_torque_demand_nm", 1.0),
    "engine_speed_rpm": ("engine_speed_rad_s", 1.0 / RPM),
    "engine_torque_nm": ("engine_torque_nm", 1.0),
    "generator_speed_rpm": ("generator_speed_rad_s", 1.0 / RPM),
    "generator_torque_nm": ("generator_torque_nm", 1.0),
    "motor_speed_rpm": ("motor_speed_rad_s", 1.0 / RPM),
    "motor_torque_nm": ("motor_torque_nm", 1.0),
    "battery_power_kw": ("battery_power_w", 1e-3),
    "battery_voltage_v": ("battery_voltage_v", 1.0),
    "battery_current_a": ("battery_current_a", 1.0),
    "soc": ("soc", 1.0),
    "battery_temp_c": ("battery_temp_k", 1.0),  # offset applied below
    "engine_temp_c": ("engine_temp_k", 1.0),  # offset applied below
    "fuel_rate_gps": ("fuel_rate_kg_s", 1e3),
    "fuel_g_step": ("fuel_kg_step", 1e3),
    "gen_brake_engaged": ("gen_brake_locked", 1.0),
    "friction_brake_torque_nm": ("friction_brake_torque_nm", 1.0),
    "wheel_torque_delivered_nm": ("wheel_torque_delivered_nm", 1.0),
    "overrides": ("overrides", 1.0),
}


class StepRecord(NamedTuple):
    """What one control step did, in SI units (the environment's reward and info read it)."""

    time_s: float
    speed_mps: float
    target_speed_mps: float
    soc: float
    fuel_kg: float  # burnt in the step
    battery_chemical_j: float  # battery chemical energy used in the step (+ discharging)
    engine_starts: float
    overrides: float  # the bits of control.layout.OVERRIDE that acted in the step
    engine_speed_rad_s: float
    engine_torque_nm: float
    battery_power_w: float
    battery_temp_k: float
    mode: float  # an index of plant.layout.MODE_NAMES


INPUT_SLOTS = [CL.ROW_NAMES.index(n) for n in (  # the row columns inputs_after_step() reads, in its order
    "speed_mps", "accel_mps2", "demand_power_w", "soc", "battery_discharge_limit_w", "battery_charge_limit_w",
    "engine_mode", "engine_speed_rad_s", "gen_brake_locked")]
RECORD_SLOTS = [CL.ROW_NAMES.index(n) for n in (
    "time_s", "speed_mps", "target_speed_mps", "soc", "fuel_kg_step", "battery_chemical_j_step", "engine_starts_step",
    "overrides", "engine_speed_rad_s", "engine_torque_nm", "battery_power_w", "battery_temp_k", "mode")]


_SUMMED = [i for i, n in enumerate(StepRecord._fields) if n in ("fuel_kg", "battery_chemical_j", "engine_starts")]
_OVERRIDES = StepRecord._fields.index("overrides")


def inputs_after_step(time_s, row, battery_temp_k, engine_temp_k, target, target_next, grade, warm_up) -> SupervisoryInput:
    """The :class:`SupervisoryInput` after a control step, from the ``INPUT_SLOTS`` values of its
    last row (a list of numbers, or of columns for a batch of vehicles, which gives a
    SupervisoryInput of arrays). The temperatures come from the state, which a soak since the
    row has moved."""
    speed, accel, demand, soc, dis, chg, mode, engine_speed, locked = row
    return SupervisoryInput(time_s, speed, target, target_next, accel, demand, grade, soc, battery_temp_k - KELVIN,
                            dis, chg, mode == ENGINE_ON, engine_speed, locked > 0.5, engine_temp_k - KELVIN, warm_up)


def _whole_steps(name: str, value, dt_s: float, largest: float) -> int:
    """Plant steps in ``value`` seconds: a positive whole multiple of the plant step, at most ``largest``."""
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value)
            and 0 < value <= largest + 1e-12):
        raise ConfigError(f"{name} = {value!r} is not allowed: expected a whole multiple of the plant step {dt_s:g} s, "
                          f"at most {largest:g} s")
    steps = int(round(value / dt_s))
    if steps < 1 or abs(steps * dt_s - value) > 1e-9 * max(1.0, value):
        raise ConfigError(f"{name} = {value!r} must be a positive whole multiple of the plant step {dt_s}")
    return steps


@dataclass
class Result:
    """The outcome of :func:`simulate`: one trace row per control step, and the run's metrics."""

    trace: pd.DataFrame
    metrics: dict
    vehicle: Vehicle
    cycle: Cycle


class DriveSession:
    """One vehicle driving one cycle, one control step at a time: the engine of :func:`simulate`
    and of the Gymnasium environment.

    Each :meth:`step` holds a supervisory command for ``control_dt_s`` while the compiled loop runs
    the driver, the low-level control and the plant at the plant step, and fills the trace rows of
    that step: one at its end, or one every ``sample_dt_s`` (a whole multiple of the plant step
    that divides the control step).
    """

    def __init__(self, vehicle: Vehicle, cycle: Cycle, *, control_dt_s: float = 1.0, dt_s: float = DEFAULT_DT_S,
                 soc_initial: float = 0.6, mu_road: float = 1.0, ambient_temp_c: float = 25.0,
                 sample_dt_s: float | None = None, engine_temp_c: float | None = None):
        steps = _whole_steps("control_dt_s", control_dt_s, dt_s, MAX_CONTROL_DT_S)
        sample_dt_s = control_dt_s if sample_dt_s is None else sample_dt_s
        sample_steps = _whole_steps("sample_dt_s", sample_dt_s, dt_s, control_dt_s)
        if steps % sample_steps:
            raise ConfigError(f"sample_dt_s = {sample_dt_s!r} is not allowed: it must divide the control step "
                              f"{control_dt_s:g} s")
        if not (0.05 <= mu_road <= 1.5):
            raise ConfigError(f"mu_road = {mu_road!r} is not allowed: expected 0.05 to 1.5")
        if not (-50.0 <= ambient_temp_c <= 60.0):
            raise ConfigError(f"ambient_temp_c = {ambient_temp_c!r} is not allowed: expected -50 to 60")
        self.vehicle, self.cycle = vehicle, cycle
        self.control_dt_s, self.dt_s, self.steps_per_row = float(control_dt_s), float(dt_s), steps
        self.sample_dt_s, self.sample_steps, self.rows_per_step = float(sample_dt_s), sample_steps, steps // sample_steps
        self.n_steps = int(np.ceil(cycle.duration_s / control_dt_s - 1e-9))
        self.soc_initial, self.mu_road = soc_initial, mu_road
        self.ambient_k = ambient_temp_c + KELVIN
        self.plant = Plant(vehicle, dt_s=dt_s)
        if engine_temp_c is None:  # a test after a warm-up drive starts warm, any other run at the ambient
            engine_temp_c = None if cycle.warm_start else ambient_temp_c
        self.plant.reset(soc=soc_initial, battery_temp_c=ambient_temp_c, engine_temp_c=engine_temp_c)
        self.engine_temp_initial_c = float(self.plant.state[PL.S.eng_temp] - KELVIN)
        self._soaks = sorted(cycle.soaks)  # still ahead
        self.control_params, self.tables = build_control_params(vehicle, self.plant.params, self.plant.tables)
        self.control_state = np.zeros(CL.CONTROL_STATE_SIZE)
        # a run that starts below the warm-up threshold starts warming (the 5 K margin is for a
        # warm engine that has cooled, docs/model.md §13.2)
        self.control_state[CL.K.warming] = float(self.engine_temp_initial_c + KELVIN
                                                 < self.control_params.low_level.warm_up_on_below_k)
        self.rows = np.zeros((self.n_steps * self.rows_per_step, CL.ROW_SIZE))
        self.requests = np.zeros(self.n_steps)
        self.k = 0
        # the schedule on the control grid, looked up by index each step (one np.interp per episode)
        grid = np.arange(self.n_steps + 2) * control_dt_s
        self._target_on_grid = cycle.target_speed(grid).tolist()
        self._grade_on_grid = np.interp(grid, cycle.time_s, cycle.grade).tolist()
        x = self.plant.state
        self._initial_limits = tuple(map(float, power_limits(self.plant.params.battery, self.tables, x[PL.S.soc],
                                                             x[PL.S.batt_temp])))
        self._cycle_arrays = tuple(np.array(a, dtype=np.float64) for a in (cycle.time_s, cycle.speed_mps,
                                                                            cycle.grade))  # own, writable copies
        self._drive = _compiled_drive(self._drive_args(0.0, False, self._rows_of(0)))  # typed once (_jit.entry_point)

    def __getstate__(self):  # the compiled entry point is the process's own: looked up again after unpickling
        state = dict(self.__dict__)
        state.pop("_drive")
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._drive = _compiled_drive(self._drive_args(0.0, False, self._rows_of(0)))

    @property
    def n_rows(self) -> int:
        """Control steps of the cycle (kept for callers that count steps by it)."""
        return self.n_steps

    @property
    def done(self) -> bool:
        return self.k >= self.n_steps

    @property
    def time_s(self) -> float:
        return self.k * self.control_dt_s

    @property
    def last_row(self) -> np.ndarray | None:
        """The row at the end of the last control step."""
        return self.rows[self.k * self.rows_per_step - 1] if self.k > 0 else None

    def _rows_of(self, k: int) -> np.ndarray:
        return self.rows[k * self.rows_per_step: (k + 1) * self.rows_per_step]

    def inputs(self) -> SupervisoryInput:
        """What the supervisory controller sees before the next step: the state at the end of the
        last one (the power limits as its last plant step saw them)."""
        k = self.k
        x = self.plant.state
        if k == 0:
            speed, accel, demand, soc, temp_k = float(x[PL.S.speed]), float(x[PL.S.accel]), 0.0, float(x[PL.S.soc]), \
                float(x[PL.S.batt_temp])
            (dis, chg), engine_on, engine_speed, locked = self._initial_limits, False, float(x[PL.S.omega_eng]), False
            return SupervisoryInput(0.0, speed, self._target_on_grid[0], self._target_on_grid[1], accel, demand,
                                    self._grade_on_grid[0], soc, temp_k - KELVIN, dis, chg, engine_on, engine_speed,
                                    locked, float(x[PL.S.eng_temp]) - KELVIN, warming_up(self.control_state))
        return inputs_after_step(k * self.control_dt_s, self.rows[k * self.rows_per_step - 1][INPUT_SLOTS].tolist(),
                                 float(x[PL.S.batt_temp]), float(x[PL.S.eng_temp]), self._target_on_grid[k],
                                 self._target_on_grid[k + 1], self._grade_on_grid[k], warming_up(self.control_state))

    def step(self, engine_power_w: float, gen_brake: bool) -> StepRecord:
        """Hold the command for one control step; return what it did (its rows, in the columns of
        ``control.layout.ROW_NAMES``, are the last ``rows_per_step`` of ``rows[: k * rows_per_step]``)."""
        if self.done:
            raise RuntimeError("the cycle is over: reset before stepping again")
        power = float(engine_power_w)
        if not np.isfinite(power):
            raise ConfigError(f"engine_power_w = {engine_power_w!r} at t = {self.time_s:g} s: it must be a finite number of watts")
        rows = self._rows_of(self.k)
        self.requests[self.k] = power
        ok = self._drive(*self._drive_args(power, bool(gen_brake), rows))
        self.k += 1
        if not ok:
            faulted = rows[np.flatnonzero(rows[:, PL.O.fault] != 0)[0]] if (rows[:, PL.O.fault] != 0).any() else rows[-1]
            raise PlantFault(fault_message(faulted))
        self.soak_if_due()
        return self.last_record()

    @property
    def next_soak_s(self) -> float:
        """When the cycle's next soak starts (infinity if none is left)."""
        return self._soaks[0][0] if self._soaks else float("inf")

    def soak_if_due(self) -> None:
        """Park the car for the soaks that start by now (``k`` control steps in)."""
        while self._soaks and self.time_s >= self._soaks[0][0] - 1e-9:
            self._soak(self._soaks.pop(0)[1])

    def _soak(self, duration_s: float) -> None:
        """The test's soak: the car parked with the engine off for ``duration_s``, as a jump of the
        plant's slow states (no control step passes while it is parked)."""
        self.plant.soak(duration_s, self.ambient_k - KELVIN)
        cs = self.control_state
        for slot in ("driver_integral", "speed_integral", "engine_torque", "gb_locked", "gb_engaged", "engine_mode_last",
                     "engine_target", "request", "mg1_command", "brake_command", "gen_speed", "last_accel",
                     "demand_last", "demand_response", "transition_left_s"):
            cs[getattr(CL.K, slot)] = 0.0

    def _drive_args(self, power: float, gen_brake: bool, rows: np.ndarray) -> tuple:
        """The arguments of the compiled drive loop for one control step."""
        t, v, g = self._cycle_arrays
        return (self.plant.params, self.control_params, self.tables, self.plant.state, self.plant.books,
                self.control_state, t, v, g, self.steps_per_row, self.sample_steps, self.dt_s, power, gen_brake,
                float(self.mu_road), float(self.ambient_k), rows)

    def last_record(self) -> StepRecord | None:
        """The :class:`StepRecord` of the last control step (``None`` before the first)."""
        if self.k == 0:
            return None
        rows = self._rows_of(self.k - 1)
        record = rows[-1][RECORD_SLOTS].tolist()
        if self.rows_per_step > 1:  # the step's totals, over its rows
            for i in _SUMMED:
                record[i] = float(rows[:, RECORD_SLOTS[i]].sum())
            record[_OVERRIDES] = float(np.bitwise_or.reduce(rows[:, CL.R.overrides].astype(np.int64)))
        return StepRecord._make(record)

    def trace(self) -> pd.DataFrame:
        """The rows so far, in the trace's public columns and units."""
        frame = pd.DataFrame(self.rows[: self.k * self.rows_per_step], columns=list(CL.ROW_NAMES))
        trace = pd.DataFrame({name: frame[src] * scale for name, (src, scale) in TRACE_COLUMNS.items()})
        trace["battery_temp_c"] = frame["battery_temp_k"] - KELVIN
        trace["engine_temp_c"] = frame["engine_temp_k"] - KELVIN
        trace["engine_power_request_kw"] = np.repeat(self.requests[: self.k], self.rows_per_step) * 1e-3
        trace["mode"] = [PL.MODE_NAMES[int(m)] for m in frame["mode"]]
        trace["gen_brake_engaged"] = trace["gen_brake_engaged"].astype(bool)
        trace["overrides"] = trace["overrides"].astype(int)
        return trace

    def fuel_metrics(self) -> dict:
        """The drive so far: distance, fuel, SOC and SOC-corrected fuel (:func:`fuel_metrics`)."""
        return fuel_metrics(self.plant, self.soc_initial)

    def metrics(self, trace: pd.DataFrame | None = None, wall_time_s: float = float("nan")) -> dict:
        trace = self.trace() if trace is None else trace
        metrics = _metrics(self.plant, self.control_state, trace, self.cycle, wall_time_s, self.soc_initial)
        metrics["engine_temp_initial_c"] = self.engine_temp_initial_c
        metrics["engine_temp_final_c"] = float(self.plant.state[PL.S.eng_temp] - KELVIN)
        if self.cycle.bags:
            metrics.update(bag_metrics(self.vehicle, self.cycle, self.rows[: self.k * self.rows_per_step]))
        return metrics


def bag_metrics(vehicle: Vehicle, cycle: Cycle, rows: np.ndarray) -> dict:
    """Each bag's distance, fuel and battery energy and its fuel economy (raw and SOC-corrected),
    and, for the FTP-75's three bags, the EPA's weighting of fuel per distance (40 CFR 86.144):
    0.43 (bags 1 + 2) + 0.57 (bags 3 + 2), as ``epa_weighted_mpg`` (SOC-corrected) and
    ``epa_weighted_raw_mpg`` (docs/model.md §12.4)."""
    t, dist = rows[:, CL.R.time_s], rows[:, CL.R.distance_m]
    density = vehicle.engine.fuel_density_kg_per_l
    bags, totals = {}, {}
    for name, start, end in cycle.bags:
        inside = (t > start + 1e-9) & (t <= end + 1e-9)
        if not inside.any():
            continue
        before = dist[np.flatnonzero(t <= start + 1e-9)[-1]] if (t <= start + 1e-9).any() else 0.0
        km = float(dist[inside][-1] - before) / 1000.0
        fuel = float(rows[inside, CL.R.fuel_kg_step].sum())
        battery = float(rows[inside, CL.R.battery_chemical_j_step].sum())
        corrected = max(fuel + accounting.fuel_equivalent_kg(vehicle, battery), 0.0)
        totals[name] = (km, fuel, corrected)
        bags[name] = {"distance_km": km, "fuel_kg": fuel, "battery_energy_used_kj": battery / 1e3,
                      "mpg": accounting.mpg(accounting.litres_per_100km(fuel, density, km)),
                      "soc_corrected_mpg": accounting.mpg(accounting.litres_per_100km(corrected, density, km))}
    out = {"bags": bags}
    if all(b in totals for b in ("bag1", "bag2", "bag3")):
        (d1, *f1), (d2, *f2), (d3, *f3) = (totals[b] for b in ("bag1", "bag2", "bag3"))
        for key, i in (("epa_weighted_raw_mpg", 0), ("epa_weighted_mpg", 1)):  # fuel raw, SOC-corrected
            kg_per_km = 0.43 * (f1[i] + f2[i]) / (d1 + d2) + 0.57 * (f3[i] + f2[i]) / (d3 + d2)
            out[key] = accounting.mpg(accounting.litres_per_100km(kg_per_km, density, 1.0))
    return out


def simulate(vehicle: Vehicle | str = DEFAULT_VEHICLE, cycle: Cycle | str = "ftp75", controller: Any = "rule",
             *, control_dt_s: float = 1.0, dt_s: float = DEFAULT_DT_S, soc_initial: float = 0.6,
             overrides: Mapping[str, Any] | None = None, mu_road: float = 1.0, ambient_temp_c: float = 25.0,
             sample_dt_s: float | None = None, engine_temp_c: float | None = None,
             progress: Callable[[int, int], None] | None = None) -> Result:
    """Drive ``vehicle`` over ``cycle`` with a supervisory ``controller``.

    ``controller`` is a registered name (``"rule"``) or an object with ``act(inputs)`` returning
    a :class:`~hev_env.control.SupervisoryCommand` (and optionally ``reset(vehicle, cycle,
    control_dt_s)``). ``control_dt_s`` is how long each supervisory command is held; it must be
    a whole multiple of the plant step ``dt_s``. The trace has a row every ``sample_dt_s``
    (default: every control step; any multiple of the plant step that divides the control step,
    e.g. 0.01 to see transients). The engine starts at ``engine_temp_c``: by default at the
    ambient, or warm on a cycle the EPA runs after a warm-up drive (``hwfet``, ``ftp75_hot``).
    ``progress(done, total)`` is called per control step.
    """
    vehicle = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle, overrides)
    cycle = load_cycle(cycle)
    ctrl = make_controller(controller)
    session = DriveSession(vehicle, cycle, control_dt_s=control_dt_s, dt_s=dt_s, soc_initial=soc_initial,
                           mu_road=mu_road, ambient_temp_c=ambient_temp_c, sample_dt_s=sample_dt_s,
                           engine_temp_c=engine_temp_c)
    if hasattr(ctrl, "reset"):
        ctrl.reset(vehicle, cycle, control_dt_s)
    start = _time.perf_counter()
    while not session.done:
        command = ctrl.act(session.inputs())
        try:
            session.step(command.engine_power_w, command.gen_brake)
        except ConfigError as exc:
            raise ConfigError(f"controller {getattr(ctrl, 'name', type(ctrl).__name__)} returned {exc}") from None
        if progress is not None:
            progress(session.k, session.n_steps)
    wall = _time.perf_counter() - start
    trace = session.trace()
    return Result(trace=trace, metrics=session.metrics(trace, wall), vehicle=vehicle, cycle=cycle)


def fuel_metrics(plant: Plant, soc_initial: float) -> dict:
    """A drive's distance, fuel and SOC-corrected fuel, from the plant's state and energy books
    alone (no trace: what a batch's vehicle, whose session keeps none, can report)."""
    v = plant.vehicle
    books = plant.energy_balance()
    distance_km = plant.state[PL.S.distance] / 1000.0
    fuel_kg = books["fuel_chemical"] / accounting.fuel_lhv_j_per_kg(v)
    fuel_equiv_kg = accounting.fuel_equivalent_kg(v, books["battery_chemical"])  # fuel to put the battery energy back

    def per_100km(kg):
        return accounting.litres_per_100km(kg, v.engine.fuel_density_kg_per_l, distance_km)

    l100 = per_100km(fuel_kg)
    l100_corr = per_100km(max(fuel_kg + fuel_equiv_kg, 0.0))
    return {
        "distance_km": distance_km,
        "duration_s": float(plant.state[PL.S.time]),
        "fuel_kg": fuel_kg,
        "fuel_l_per_100km": l100,
        "mpg": accounting.mpg(l100),
        "soc_initial": soc_initial,
        "soc_final": float(plant.state[PL.S.soc]),
        "soc_corrected_l_per_100km": l100_corr,
        "soc_corrected_mpg": accounting.mpg(l100_corr),
        "soc_correction_efficiency": accounting.soc_correction_efficiency(v),
        "battery_energy_used_kj": books["battery_chemical"] / 1e3,
    }


def _metrics(plant: Plant, cs: np.ndarray, trace: pd.DataFrame, cycle: Cycle, wall: float, soc_initial: float) -> dict:
    steps = max(cs[CL.K.steps], 1.0)
    power = trace["battery_power_kw"].to_numpy()
    metrics = {
        **fuel_metrics(plant, soc_initial),
        "engine_on_fraction": cs[CL.K.engine_on_steps] / steps,
        "engine_starts": int(cs[CL.K.engine_starts]),
        "battery_power_mean_abs_kw": float(np.mean(np.abs(power))),
        "battery_power_rms_kw": float(np.sqrt(np.mean(power * power))),
        "mode_fractions": {name: cs[CL.K.mode_steps + i] / steps for i, name in enumerate(PL.MODE_NAMES)},
        "speed_error_rms_mps": float(np.sqrt(cs[CL.K.err_sq_sum] / steps)),
        "speed_error_max_mps": float(cs[CL.K.err_max]),
        "energy_residual_fraction": plant.energy_balance()["residual_fraction"],
        "override_fractions": {name: cs[CL.K.override_steps + i] / steps for i, name in enumerate(CL.OVERRIDE_NAMES)},
        **drivability_metrics(cs),
        "wall_time_s": wall,
    }
    reached = np.flatnonzero(trace["speed_mps"].to_numpy() >= MPH_60)
    if reached.size:
        i = reached[0]
        t, s = trace["time_s"].to_numpy(), trace["speed_mps"].to_numpy()
        t_cross = t[i] if i == 0 else float(np.interp(MPH_60, [s[i - 1], s[i]], [t[i - 1], t[i]]))
        launch = _launch_time(cycle)
        metrics["time_0_60_s"] = t_cross - launch
    return metrics


def _launch_time(cycle: Cycle) -> float:
    """When the target first leaves zero (the start of a 0-60 mph run)."""
    moving = np.flatnonzero(cycle.speed_mps > 0)
    return float(cycle.time_s[moving[0] - 1]) if moving.size and moving[0] > 0 else 0.0
