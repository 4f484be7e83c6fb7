"""A quasi-static model of the same vehicle (docs/model.md §14), over candidate supervisory
controls, for the supervisory optimisers (ECMS, dynamic programming) and the rule's preview of
the road load.

For a road state (speed, acceleration, grade) and candidate controls (engine power, parallel
mode or not) it returns the fuel rate, the battery's terminal power and whether the candidate is
feasible. It is built from the plant's own parameters (``build_plant_params``: SI units, the same
tables) and calls the same compiled functions as the plant and the low-level control: the
engine on its least-fuel operating line within MG1's speed window (or at the synchronous speed
in parallel mode), MG1 reacting the engine, MG2 making up the wheel torque, machine losses from
their loss maps, regeneration fading towards a stop, the road load of the driver's feed-forward.
It leaves out what only the dynamic plant has (lags, the engine's speed transients, tyre slip,
shaft wind-up): that difference is what replaying a plan in the plant measures.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import Vehicle
from ..plant._jit import entry_point, jit
from ..plant.battery import open_circuit_voltage, resistance_temperature_factor
from ..plant.engine import cold_factor, friction_torque, fuel_rate, max_torque
from ..plant.electric_machine import torque_limit
from ..plant.maps import curve_arrays, interp1
from ..plant.plant import DEFAULT_DT_S, build_plant_params
from ..plant.road_load import road_grade, road_load_force
from ..plant.transaxle import transaxle_drag
from ..units import KELVIN
from .loop import build_control_params
from .low_level import engine_speed_window, regen_share
from .machines import electrical_power, engine_share_at_mg2
from .operating_line import operating_line


@dataclass
class Evaluation:
    fuel_kg_s: np.ndarray
    battery_power_w: np.ndarray  # terminal power, + discharging
    feasible: np.ndarray  # within the engine, machine and battery limits


@jit
def axle_torque(p, m_eq, speed, accel, rise_over_run):
    """Torque at the axle [N m] that follows (speed, accel) on a grade (rise over run)."""
    return (m_eq * accel + road_load_force(p.road, speed, road_grade(rise_over_run))) * p.driveline.wheel_radius_m


@jit
def evaluate_candidates(p, lp, tables, v_ref, speed, t_axle, charge_limit, engine_temp_k, powers, parallel, fuel,
                        p_batt, feasible):
    """Fill ``fuel`` [kg/s], ``p_batt`` [W] and ``feasible`` (before the battery's limits) for
    each candidate (``powers[k]`` W of engine power, 0: EV; ``parallel[k]``: generator brake).
    ``v_ref`` is the bus voltage the maps are evaluated at; an engine below its warm temperature
    burns the warm map's fuel at the brake torque plus its extra friction (docs/model.md §2.4)."""
    pp = p.planetary
    r = p.driveline.wheel_radius_m
    dr = pp.drive_ratio
    w_m = max(speed, 0.0) / r / dr
    w_lo, w_hi = engine_speed_window(lp, pp, w_m)
    idle, eng_max = lp.idle_speed_rad_s, lp.engine_max_speed_rad_s
    wheel = t_axle if t_axle >= 0.0 else t_axle * regen_share(lp, speed)
    t_m_lim = torque_limit(p.mg2, tables, w_m, v_ref)
    drag = transaxle_drag(p.transaxle, tables, dr, w_m, wheel)  # the transaxle's losses at the motor axis
    for k in range(powers.size):
        power = powers[k]
        on = power > 0.0
        par = parallel[k] and on
        ok = True
        w_e = 0.0
        t_e = 0.0
        extra = 0.0
        if on:
            if par:
                w_e = pp.b * w_m / pp.a
                ok = lp.gen_brake_fitted and idle <= w_e <= eng_max
            else:
                w_line = max(interp1(tables, lp.operating_line, power), idle)
                w_e = min(max(w_line, max(w_lo, idle)), min(w_hi, eng_max))
            w_e = max(w_e, 1e-3)
            t_e = power / w_e
            extra = (cold_factor(p.engine, engine_temp_k) - 1.0) * friction_torque(p.engine, tables, w_e)
            ok = ok and t_e + extra <= max_torque(p.engine, tables, w_e) + 1e-9
        t_gen = -t_e / pp.a if (on and not par) else 0.0
        w_gen = pp.a * w_e - pp.b * w_m
        if on and not par:
            ok = ok and abs(t_gen) <= torque_limit(p.mg1, tables, w_gen, v_ref)
        t_m = wheel * dr - engine_share_at_mg2(pp, par, t_e, t_gen) - drag
        if t_axle >= 0.0:
            ok = ok and abs(t_m) <= t_m_lim + 1e-9
        else:
            t_m = min(max(t_m, -t_m_lim), t_m_lim)
        pb = electrical_power(p.mg2, tables, t_m, w_m, v_ref) + p.battery.accessory_power_w
        if on and not par:
            pb += electrical_power(p.mg1, tables, t_gen, w_gen, v_ref)
        if t_axle < 0.0:  # regeneration beyond the charge limit goes to the friction brakes
            pb = max(pb, -charge_limit)
        fuel[k] = fuel_rate(p.engine, tables, w_e, max(t_e, 0.0) + extra) if on else 0.0
        p_batt[k] = pb
        feasible[k] = ok


@jit
def battery_temperature_terms(p, tables, temps_k, ocv_offset_v, resistance_factor, limit_factor):
    """For each battery temperature of ``temps_k``: the OCV's offset from the reference
    temperature's [V], the internal resistance's factor (Arrhenius) and the power limits' factor,
    as the plant's battery computes them (docs/model.md §6)."""
    for k in range(temps_k.size):
        t = temps_k[k]
        # (the plant's offset is the same at every SOC: read at one)
        ocv_offset_v[k] = open_circuit_voltage(p, tables, 0.5, t) - open_circuit_voltage(p, tables, 0.5, p.reference_temp_k)
        resistance_factor[k] = resistance_temperature_factor(p, t)
        limit_factor[k] = interp1(tables, p.limit_vs_temp, t)


class QuasiStaticModel:
    """The vehicle's quasi-static model (see the module docstring)."""

    def __init__(self, vehicle: Vehicle, dt_s: float = DEFAULT_DT_S):
        self.vehicle = vehicle
        self.params, plant_tables = build_plant_params(vehicle, dt_s)
        control, self.tables = build_control_params(vehicle, self.params, plant_tables)
        self.low_level = control.low_level
        self.mass_eq = control.driver.equivalent_mass_kg
        self.line = operating_line(vehicle.engine)
        self.lhv = self.params.engine.fuel_lhv_j_per_kg
        self.has_gen_brake = bool(self.low_level.gen_brake_fitted)
        bat = self.params.battery
        self.v_ref = float(self.params.mg1.reference_voltage_v)  # the maps' own voltage
        self._ocv = curve_arrays(self.tables, bat.ocv)
        self._r_dis = curve_arrays(self.tables, bat.resistance_discharge)
        self._r_chg = curve_arrays(self.tables, bat.resistance_charge)
        self._dis_vs_soc = curve_arrays(self.tables, bat.discharge_limit_vs_soc)
        self._chg_vs_soc = curve_arrays(self.tables, bat.charge_limit_vs_soc)
        # called once per control step: the compiled entry points, typed once (_jit.entry_point)
        self._axle_torque = entry_point(axle_torque, (self.params, self.mass_eq, 0.0, 0.0, 0.0))
        self.warm_temp_k = float(self.params.engine.warm_temp_k)
        probe = np.zeros(1)
        self._evaluate = entry_point(evaluate_candidates, (self.params, self.low_level, self.tables, self.v_ref, 0.0, 0.0,
                                                           0.0, 0.0, probe, np.zeros(1, np.bool_), probe, probe,
                                                           np.zeros(1, np.bool_)))

    # --- road ------------------------------------------------------------------------------------
    def axle_torque(self, speed: float, accel: float, grade: float = 0.0) -> float:
        """Torque at the axle [N m] that follows (speed, accel) on a grade (rise over run)."""
        return self._axle_torque(self.params, self.mass_eq, float(speed), float(accel), float(grade))

    def tractive_power(self, speed: float, accel: float, grade: float = 0.0) -> float:
        """Power at the wheels [W] that follows (speed, accel) on a grade."""
        return self.axle_torque(speed, accel, grade) * float(speed) / self.params.driveline.wheel_radius_m

    # --- candidates -------------------------------------------------------------------------------
    def evaluate(self, speed: float, accel: float, grade: float, engine_power_w, parallel,
                 discharge_limit_w: float = np.inf, charge_limit_w: float = np.inf,
                 engine_temp_k: float | None = None) -> Evaluation:
        """Fuel, battery power and feasibility of candidate controls at one road state.

        ``engine_power_w`` and ``parallel`` are arrays of the same shape (0 W: engine off, EV);
        ``engine_temp_k`` (default: warm) prices a cold engine's extra friction."""
        temp_k = self.warm_temp_k if engine_temp_k is None else float(engine_temp_k)
        powers = np.ascontiguousarray(engine_power_w, dtype=np.float64)
        par = np.ascontiguousarray(parallel, dtype=np.bool_)
        fuel, p_batt, ok = np.empty_like(powers), np.empty_like(powers), np.empty(powers.shape, np.bool_)
        t_axle = self.axle_torque(speed, accel, grade)
        self._evaluate(self.params, self.low_level, self.tables, self.v_ref, float(speed), t_axle, float(charge_limit_w),
                       temp_k, powers.reshape(-1), par.reshape(-1), fuel.reshape(-1), p_batt.reshape(-1), ok.reshape(-1))
        ok &= (p_batt <= discharge_limit_w) & (p_batt >= -charge_limit_w - 1.0)
        return Evaluation(fuel, p_batt, ok)

    # --- battery ---------------------------------------------------------------------------------
    def power_limits(self, soc):
        """(discharge, charge) power limits [W] at SOC(s), before their temperature derating
        (a factor of :meth:`battery_temperature_terms`: 1 from 10 to 45 C on the shipped vehicles)."""
        bat = self.params.battery
        return (bat.discharge_power_max_w * np.interp(soc, *self._dis_vs_soc),
                bat.charge_power_max_w * np.interp(soc, *self._chg_vs_soc))

    def battery_temperature_terms(self, temp_c) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """At each battery temperature [deg C]: (the OCV's offset [V] from :meth:`battery_tables`'
        reference temperature, the factor on its resistances, the factor on :meth:`power_limits`)."""
        temps_k = np.ascontiguousarray(temp_c, dtype=np.float64).reshape(-1) + KELVIN
        out = np.empty(temps_k.size), np.empty(temps_k.size), np.empty(temps_k.size)
        battery_temperature_terms(self.params.battery, self.tables, temps_k, *out)
        return out

    def battery_tables(self, soc):
        """(OCV [V], discharge and charge resistance [ohm]) at SOC(s), at the reference temperature."""
        return np.interp(soc, *self._ocv), np.interp(soc, *self._r_dis), np.interp(soc, *self._r_chg)

    @property
    def capacity_ah(self) -> float:
        return float(self.params.battery.capacity_ah)

    @property
    def coulombic_efficiency(self) -> float:
        return float(self.params.battery.coulombic_efficiency)

    def battery_current(self, soc, power_w):
        """Current [A] for a terminal power at SOC(s), the physical root of R I^2 - OCV I + P = 0
        at the reference temperature (no RC branch); broadcasts ``soc`` against ``power_w``.
        Beyond the maximum-power point OCV^2/4R it gives 2P/OCV, more than the plant can draw
        (the plant holds I = OCV/2R): such candidates are past the discharge limit and infeasible.
        Returns (current, OCV)."""
        ocv = np.interp(soc, *self._ocv)
        r = np.where(power_w > 0, np.interp(soc, *self._r_dis), np.interp(soc, *self._r_chg))
        disc = np.maximum(ocv * ocv - 4 * r * power_w, 0.0)
        return 2 * power_w / (ocv + np.sqrt(disc)), ocv

    def soc_rate(self, soc, power_w):
        """dSOC/dt [1/s] and the chemical power OCV I_stored [W]: a charging current stores only
        the ``coulombic_efficiency`` share of its charge (docs/model.md §6.1), as in the plant."""
        current, ocv = self.battery_current(soc, power_w)
        bat = self.params.battery
        stored = np.where(current >= 0.0, current, bat.coulombic_efficiency * current)
        return -stored / (3600.0 * bat.capacity_ah), ocv * stored
