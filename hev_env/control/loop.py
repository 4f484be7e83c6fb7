"""The compiled drive loop: driver, low-level control and plant, at the plant step, for one
control step of a held supervisory command. Python is entered once per control step."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import prange
from numba.typed import List

from ..params import Vehicle
from ..plant._jit import entry_point, jit_alloc, jit_inline, jit_parallel
from ..plant.core import operating_limits, plant_step_on
from ..plant.engine import ENGINE_ON, ENGINE_STARTING
from ..plant.layout import B, COMMAND_SIZE, E, ENV_SIZE, FAULT, O, OUTPUT_SIZE, S
from ..plant.maps import TableBuilder, interp_at, seek
from ..plant.road_load import road_grade
from ..units import KELVIN, RPM
from .driver import DriverParams, driver_step
from .drivability import DIP_FLOOR_SHARE, DrivabilityParams, delivered_wheel_torque, drivability_step, friction_brake_torque
from .driver import available_wheel_torque
from .layout import K, OVERRIDE, R
from .low_level import LowLevelParams, controlled_plant, low_level_step
from .operating_line import operating_line


MAX_ROLLBACK_M_S = 10.0  # a car rolling backwards faster than this while driven is a drive that cannot be done


class ControlParams(NamedTuple):
    driver: DriverParams
    low_level: LowLevelParams
    drivability: DrivabilityParams


def build_control_params(vehicle: Vehicle, plant_params, plant_tables: np.ndarray) -> tuple[ControlParams, np.ndarray]:
    """Driver and low-level parameters of ``vehicle`` for its plant parameters; returns them and
    the plant's tables extended with the control's own."""
    p = plant_params
    tb = TableBuilder()
    tb.add(plant_tables)  # the plant's offsets stay valid
    line = operating_line(vehicle.engine)
    ll = vehicle.control
    wn = ll.engine_speed_bandwidth_rad_s
    low_level = LowLevelParams(
        min_engine_request_w=ll.min_engine_request_w,
        engine_max_power_w=line.max_power_w,
        operating_line=tb.curve(line.power_w, line.speed_rad_s),
        idle_speed_rad_s=vehicle.engine.idle_speed_rpm * RPM,
        engine_max_speed_rad_s=vehicle.engine.max_speed_rpm * RPM,
        mg1_max_speed_rad_s=vehicle.mg1.max_speed_rpm * RPM,
        speed_kp_per_s=2.0 * ll.engine_speed_damping_ratio * wn,
        speed_ki_per_s2=wn * wn,
        speed_ramp_rad_s2=ll.engine_speed_ramp_rpm_per_s * RPM,
        start_ramp_rad_s2=ll.engine_start_ramp_rpm_per_s * RPM,
        request_ramp_w_per_s=ll.request_ramp_kw_per_s * 1e3,
        mg1_slew_nm_per_s=float(vehicle.mg1.torque_envelope.y.max()) / max(ll.mg1_torque_rise_s, 1e-3),
        soc_engine_forced_on=ll.soc_engine_forced_on,
        forced_charge_power_w=ll.forced_charge_power_w,
        regen_min_speed_m_s=ll.regen_min_speed_m_s,
        regen_full_speed_m_s=ll.regen_full_speed_m_s,
        warm_up_on_below_k=ll.warm_up_engine_on_below_c + KELVIN if vehicle.engine.thermal else 0.0,
        warm_up_power_w=ll.warm_up_power_w,
        gen_brake_fitted=vehicle.generator_brake.capacity_nm > 0.0,
        gen_brake_engage_slip_rad_s=vehicle.generator_brake.engage_max_slip_rpm * RPM,
    )
    m_eq = vehicle.equivalent_mass_kg
    t_eng_peak = float(vehicle.engine.max_torque.y.max())
    d = vehicle.driver
    driver = DriverParams(
        speed_gain_per_s=d.speed_gain_per_s,
        integral_gain_per_s2=d.integral_gain_per_s2,
        preview_s=d.preview_s,
        hold_brake_share=d.hold_brake_share,
        stop_speed_m_s=d.stop_speed_m_s,
        equivalent_mass_kg=m_eq,
        engine_axle_torque_nm=t_eng_peak / (1.0 + p.planetary.rho) * vehicle.transmission.ring_to_axle_ratio,
        system_power_w=line.max_power_w + vehicle.battery.discharge_power_max_w,
        brake_max_torque_nm=vehicle.brakes.max_torque_nm,
    )
    tables = tb.build()
    ocv = vehicle.battery.open_circuit_voltage
    standstill_torque = available_wheel_torque(driver, p, tables, 0.0, float(np.interp(0.6, ocv.x, ocv.y)))
    pp = p.planetary
    powertrain_inertia = pp.j_mot_eff / (pp.drive_ratio ** 2 * p.driveline.wheel_radius_m)
    response_phi = p.mg2.torque_lag.phi00  # exp(-dt/tau), 0 without a lag
    bat = vehicle.battery
    drivability = DrivabilityParams(DIP_FLOOR_SHARE * standstill_torque, powertrain_inertia, response_phi,
                                    bat.discharge_power_max_w, bat.charge_power_max_w)
    return ControlParams(driver, low_level, drivability), tables


def drive(p, cp, tables, x, books, cs, cycle_t, cycle_v, cycle_g, steps, dt,
          power_request, gen_brake_request, mu_road, ambient_k, rows, sample_steps=None):
    """Run ``steps`` plant steps with the driver following the cycle and the low-level control
    serving the held supervisory command; fill ``rows`` (a row every ``sample_steps`` plant
    steps, default one row at the end; ``rows`` may be one row). Returns False on a plant fault
    (the last row's ``fault`` says which)."""
    rows = rows.reshape(-1, rows.shape[-1])
    sample = int(steps if sample_steps is None else sample_steps)
    args = (p, cp, tables, x, books, cs, cycle_t, cycle_v, cycle_g, int(steps), sample, float(dt), float(power_request),
            bool(gen_brake_request), float(mu_road), float(ambient_k), rows)
    return _compiled_drive(args)(*args)


_ENTRY_POINTS: dict = {}  # (id(p), id(cp)) -> (p, cp, entry point): looked up once per parameter set


def _plain_array(a) -> bool:
    return type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous


def _compiled_drive(args):
    """The entry point of :func:`drive_loop` for these arguments (see ``_jit.entry_point``)."""
    p, cp = args[0], args[1]
    if not hasattr(drive_loop, "overloads") or not all(map(_plain_array, args[2:9] + args[16:])):
        return drive_loop  # NUMBA_DISABLE_JIT, or unusual arrays: let numba type everything
    hit = _ENTRY_POINTS.get((id(p), id(cp)))
    if hit is None or hit[0] is not p or hit[1] is not cp:
        if len(_ENTRY_POINTS) > 64:
            _ENTRY_POINTS.clear()
        hit = _ENTRY_POINTS[(id(p), id(cp))] = (p, cp, entry_point(drive_loop, args))
    return hit[2]


class Sample(NamedTuple):
    """What a trace row keeps of the plant steps since the last one."""

    flags: int  # override bits that acted
    fuel_kg: float
    starts: int
    battery_chemical_j: float  # books at the start of the interval


@jit_inline
def count_step(cs, out, step_flags, target_next, dt):
    """The control state's statistics of one plant step; returns whether the engine started."""
    engine_on = out[O.engine_mode] == ENGINE_ON
    # a start is a crank: the engine fires after MG1 spun it up (a spinning engine's fuel coming back is not one)
    started = engine_on and cs[K.engine_mode_last] == ENGINE_STARTING
    if started:
        cs[K.engine_starts] += 1.0
    cs[K.engine_mode_last] = out[O.engine_mode]
    cs[K.engine_on_steps] += 1.0 if engine_on else 0.0
    cs[K.steps] += 1.0
    cs[K.mode_steps + int(out[O.mode])] += 1.0
    if step_flags:
        for bit in range(len(OVERRIDE)):
            if step_flags & (1 << bit):
                cs[K.override_steps + bit] += 1.0
    err = target_next - out[O.speed_mps]
    cs[K.err_sq_sum] += err * err
    cs[K.err_max] = max(cs[K.err_max], abs(err))
    return started


@jit_inline
def write_row(row, out, x, books, sample, target, accel, brake, demand, dp):
    row[:OUTPUT_SIZE] = out
    row[R.target_speed_mps] = target
    row[R.accel_pedal] = accel
    row[R.brake_pedal] = brake
    row[R.wheel_torque_demand_nm] = demand
    row[R.demand_power_w] = demand * 0.5 * (x[S.omega_wr] + x[S.omega_wl])
    row[R.overrides] = sample.flags
    row[R.friction_brake_torque_nm] = friction_brake_torque(out)
    row[R.wheel_torque_delivered_nm] = delivered_wheel_torque(dp, out)
    row[R.fuel_kg_step] = sample.fuel_kg
    row[R.battery_chemical_j_step] = books[B.battery_chemical] - sample.battery_chemical_j
    row[R.engine_starts_step] = sample.starts


@jit_alloc
def drive_loop(p, cp, tables, x, books, cs, cycle_t, cycle_v, cycle_g, steps, sample_steps, dt,
               power_request, gen_brake_request, mu_road, ambient_k, rows):
    """The compiled :func:`drive`."""
    cmd = np.zeros(COMMAND_SIZE)
    env = np.zeros(ENV_SIZE)
    out = np.zeros(OUTPUT_SIZE)
    env[E.mu_road] = mu_road
    env[E.ambient_temp_k] = ambient_k
    sample = Sample(0, 0.0, 0, books[B.battery_chemical])
    accel = brake = demand = 0.0
    preview = cp.driver.preview_s
    # the time only advances: each cycle lookup starts from the last one's bracket
    t = x[S.time]
    now = seek(cycle_t, t, np.searchsorted(cycle_t, t))
    later = seek(cycle_t, t + preview, np.searchsorted(cycle_t, t + preview))
    target_next = interp_at(cycle_t, cycle_v, t, now)
    target = target_next
    grade_value = interp_at(cycle_t, cycle_g, t, now)
    grade = road_grade(grade_value)
    controlled = controlled_plant(p)
    for i in range(steps):
        t = x[S.time]
        target = target_next  # looked up at this time at the end of the last step
        later = seek(cycle_t, t + preview, later)
        ahead = interp_at(cycle_t, cycle_v, t + preview, later)
        g = interp_at(cycle_t, cycle_g, t, now)
        if g != grade_value:  # the trigonometry only when the grade changes
            grade_value = g
            grade = road_grade(g)
        env[E.grade] = g
        speed = x[S.speed]
        accel, brake, demand = driver_step(cp.driver, p, tables, cs, target, ahead, speed, grade, x[S.v_term], dt)
        limits = operating_limits(p, tables, x)
        # the supervisory request moves to its new value at a bounded rate: no torque step each control step
        ramp = cp.low_level.request_ramp_w_per_s * dt
        cs[K.request] += min(max(power_request - cs[K.request], -ramp), ramp)
        step_flags = low_level_step(cp.low_level, controlled, tables, x, cs, limits, cs[K.request], gen_brake_request,
                                    demand, speed, dt, cmd)
        if plant_step_on(p, tables, x, books, cmd, env, grade, limits, dt, out) or out[O.speed_mps] < -MAX_ROLLBACK_M_S:
            if out[O.fault] == FAULT.none:
                out[O.fault] = FAULT.rolled_back  # the driver wants to go forwards: the drive cannot be done
            rows[min(i // sample_steps, rows.shape[0] - 1), :OUTPUT_SIZE] = out
            return False
        cs[K.engine_torque] = out[O.engine_torque_nm]
        cs[K.gb_locked] = out[O.gen_brake_locked]
        now = seek(cycle_t, x[S.time], now)
        target_next = interp_at(cycle_t, cycle_v, x[S.time], now)
        started = count_step(cs, out, step_flags, target_next, dt)
        drivability_step(cp.drivability, cs, out, x, cmd, limits.mg2_torque_max, step_flags, demand, dt)
        sample = Sample(sample.flags | step_flags, sample.fuel_kg + out[O.fuel_rate_kg_s] * dt,
                        sample.starts + (1 if started else 0), sample.battery_chemical_j)
        if (i + 1) % sample_steps == 0:
            write_row(rows[(i + 1) // sample_steps - 1], out, x, books, sample, target, accel, brake, demand,
                      cp.drivability)
            sample = Sample(0, 0.0, 0, books[B.battery_chemical])
    return True


@jit_parallel
def drive_batch(ps, cps, tables, x, books, cs, cycle_t, cycle_v, cycle_g, active, steps, dt, power_request,
                gen_brake_request, mu_road, ambient_k, rows, ok):
    """One control step of a batch of vehicles, shared among the cores: :func:`drive_loop` for each
    vehicle ``i`` with ``active[i]``, one row at the end of the step into ``rows[i]``, its return in
    ``ok[i]``. ``ps``, ``cps``, ``tables`` and the cycle arrays are typed lists, a vehicle each
    (vehicles may differ in parameters and cycle); the states, books, control states, rows and
    commands are stacked, vehicle first. Vehicle ``i`` computes exactly what a :class:`DriveSession`
    of its own computes: the same compiled code on the same numbers."""
    for j in prange(x.shape[0]):
        i = np.int64(j)  # prange's index is unsigned; the typed lists take a signed one
        if active[i]:
            rows[i, :, :] = 0.0  # a fresh row, as a session's: a fault fills only its outputs
            ok[i] = drive_loop(ps[i], cps[i], tables[i], x[i], books[i], cs[i], cycle_t[i], cycle_v[i], cycle_g[i], steps,
                               steps, dt, power_request[i], gen_brake_request[i], mu_road[i], ambient_k[i], rows[i])


# The batch's typed lists are made and updated by compiled (and so cached) functions: typed-list
# methods called from Python compile afresh in every process, 4.5 s for the batch's six lists.
@jit_alloc
def vehicle_list(item, n):
    """A typed list of ``n`` references to ``item`` (a vehicle's parameters, tables or cycle array)."""
    items = List()
    for _ in range(n):
        items.append(item)
    return items


@jit_alloc
def set_vehicle(items, i, item):
    """``items[i] = item`` in a list of :func:`vehicle_list`."""
    items[i] = item
