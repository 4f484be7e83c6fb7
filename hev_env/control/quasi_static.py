"""A quasi-static model of the same vehicle, vectorised over candidate controls, for the
supervisory optimisers (ECMS, dynamic programming).

For a road state (speed, acceleration, grade) and candidate supervisory controls (engine power,
parallel mode or not) it returns the fuel rate, the battery's terminal power and whether the
candidate is feasible, using the vehicle's own maps: the engine on its least-fuel operating line
(or at the synchronous speed in parallel mode), MG1 reacting the engine, MG2 making up the wheel
torque, machine losses from their loss maps, regeneration within MG2's envelope. It leaves out
what only the dynamic plant has (lags, the engine's speed transients, tyre slip, shaft wind-up):
that difference is what replaying a plan in the plant measures.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import Vehicle
from ..plant.road_load import GRAVITY_M_S2
from .operating_line import optimal_operating_line

RPM = np.pi / 30.0


def _interp2(x0, x1, z, q0, q1):
    """Bilinear interpolation held at the edges, vectorised over query arrays."""
    q0 = np.clip(q0, x0[0], x0[-1])
    q1 = np.clip(q1, x1[0], x1[-1])
    i = np.clip(np.searchsorted(x0, q0, side="right") - 1, 0, x0.size - 2)
    j = np.clip(np.searchsorted(x1, q1, side="right") - 1, 0, x1.size - 2)
    wi = (q0 - x0[i]) / (x0[i + 1] - x0[i])
    wj = (q1 - x1[j]) / (x1[j + 1] - x1[j])
    return (1 - wi) * ((1 - wj) * z[i, j] + wj * z[i, j + 1]) + wi * ((1 - wj) * z[i + 1, j] + wj * z[i + 1, j + 1])


@dataclass
class Evaluation:
    fuel_kg_s: np.ndarray
    battery_power_w: np.ndarray  # terminal power, + discharging
    feasible: np.ndarray  # within the engine, machine and battery limits


class QuasiStaticModel:
    def __init__(self, vehicle: Vehicle):
        self.vehicle = v = vehicle
        tr, wt = v.transmission, v.wheels
        self.rho = tr.rho
        self.a = (1 + self.rho) / self.rho
        self.k_r = 1.0 / tr.motor_to_ring_ratio
        self.b = self.k_r / self.rho
        self.drive_ratio = 1.0 / (tr.motor_to_ring_ratio * tr.ring_to_axle_ratio)
        self.r = wt.rolling_radius_m
        self.mass_eq = v.equivalent_mass_kg
        self.line = optimal_operating_line(v.engine)
        self.lhv = v.engine.fuel_lhv_mj_per_kg * 1e6
        e = v.engine
        self.idle = e.idle_speed_rpm * RPM
        self.eng_max_speed = e.max_speed_rpm * RPM
        self.mg1_max_speed = 0.95 * v.mg1.max_speed_rpm * RPM
        self.has_gen_brake = v.generator_brake.capacity_nm > 0
        c = v.control
        self.regen_min, self.regen_full = c.regen_min_speed_m_s, c.regen_full_speed_m_s

    # --- road ------------------------------------------------------------------------------------
    def axle_torque(self, speed, accel, grade=0.0):
        """Torque at the axle [N m] that follows (speed, accel) on a grade (rise over run)."""
        b = self.vehicle.vehicle
        speed = np.asarray(speed, dtype=float)
        moving = speed > 0.05
        angle = np.arctan(grade)
        force = (self.mass_eq * accel + 0.5 * b.air_density_kg_m3 * b.drag_coefficient * b.frontal_area_m2 * speed**2
                 + moving * (GRAVITY_M_S2 * b.rolling_coeff * b.test_mass_kg * np.cos(angle) + b.b0_n)
                 + b.b1_n_per_m_s * speed + b.b2_n_per_m2_s2 * speed**2 + GRAVITY_M_S2 * b.test_mass_kg * np.sin(angle))
        return force * self.r

    # --- maps ------------------------------------------------------------------------------------
    def _engine_max_torque(self, w):
        e = self.vehicle.engine
        return np.interp(w, e.max_torque.x * RPM, e.max_torque.y)

    def _fuel(self, w, t):
        f = self.vehicle.engine.fuel_map
        return _interp2(f.x * RPM, f.y, f.z * 1e-3, w, np.maximum(t, 0.0))

    def _limit(self, m, w):
        return np.where(np.abs(w) < m.max_speed_rpm * RPM, np.interp(np.abs(w), m.torque_envelope.x * RPM, m.torque_envelope.y), 0.0)

    def _electrical(self, m, t, w):
        lm = m.loss_map
        return t * w + _interp2(lm.x * RPM, lm.y, lm.z, np.abs(w), np.abs(t))

    # --- candidates -------------------------------------------------------------------------------
    def evaluate(self, speed: float, accel: float, grade: float, engine_power_w, parallel,
                 discharge_limit_w: float = np.inf, charge_limit_w: float = np.inf) -> Evaluation:
        """Fuel, battery power and feasibility of candidate controls at one road state.

        ``engine_power_w`` and ``parallel`` are arrays of the same shape (0 W: engine off, EV)."""
        p = np.asarray(engine_power_w, dtype=float)
        par = np.asarray(parallel, dtype=bool) & (p > 0)
        t_axle = float(self.axle_torque(speed, accel, grade))
        w_wheel = max(speed, 0.0) / self.r
        w_m = w_wheel / self.drive_ratio
        on = p > 0
        # engine speed: the operating line within MG1's speed range, or synchronous in parallel
        w_line = np.maximum(np.interp(p, self.line.power_w, self.line.speed_rad_s), self.idle)
        w_lo = (self.b * w_m - self.mg1_max_speed) / self.a
        w_hi = (self.b * w_m + self.mg1_max_speed) / self.a
        w_e = np.where(par, self.b * w_m / self.a, np.clip(w_line, np.maximum(w_lo, self.idle), min(w_hi, self.eng_max_speed)))
        w_e = np.where(on, np.maximum(w_e, 1e-3), 0.0)
        t_e = np.where(on, p / np.maximum(w_e, 1e-3), 0.0)
        feasible = (t_e <= self._engine_max_torque(w_e) + 1e-9) & (~par | self.has_gen_brake)
        feasible &= ~par | ((w_e >= self.idle) & (w_e <= self.eng_max_speed))
        t_gen = np.where(on & ~par, -t_e / self.a, 0.0)
        w_gen = self.a * w_e - self.b * w_m
        feasible &= (np.abs(t_gen) <= self._limit(self.vehicle.mg1, w_gen)) | ~(on & ~par)
        engine_share = np.where(par, t_e * self.b / self.a, -self.b * t_gen)  # at the MG2 shaft
        wheel = t_axle
        if t_axle < 0:  # braking: regeneration fades out towards a stop, friction takes the rest
            fade = np.clip((speed - self.regen_min) / (self.regen_full - self.regen_min), 0.0, 1.0)
            wheel = t_axle * fade
        t_m = wheel * self.drive_ratio - engine_share
        t_m_lim = self._limit(self.vehicle.mg2, w_m)
        if t_axle >= 0:
            feasible &= np.abs(t_m) <= t_m_lim + 1e-9
        else:
            t_m = np.clip(t_m, -t_m_lim, t_m_lim)
        p_batt = (self._electrical(self.vehicle.mg1, t_gen, w_gen) * (on & ~par) + self._electrical(self.vehicle.mg2, t_m, w_m)
                  + self.vehicle.battery.accessory_power_w)
        if t_axle < 0:  # regeneration cut to the charge limit (the friction brakes take it)
            p_batt = np.maximum(p_batt, -charge_limit_w)
        feasible &= (p_batt <= discharge_limit_w) & (p_batt >= -charge_limit_w - 1.0)
        fuel = np.where(on, self._fuel(w_e, t_e), 0.0)
        return Evaluation(fuel, p_batt, feasible)

    # --- battery ---------------------------------------------------------------------------------
    def battery_current(self, soc, power_w):
        """Current [A] for a terminal power at SOC(s), by the closed-form root (clipped at the
        maximum-power point); broadcasts ``soc`` against ``power_w``."""
        bat = self.vehicle.battery
        ocv = np.interp(soc, bat.open_circuit_voltage.x, bat.open_circuit_voltage.y)
        r_dis = np.interp(soc, bat.internal_resistance.x, bat.internal_resistance["discharge_ohm"])
        r_chg = np.interp(soc, bat.internal_resistance.x, bat.internal_resistance["charge_ohm"])
        r = np.where(power_w > 0, r_dis, r_chg)
        disc = np.maximum(ocv * ocv - 4 * r * power_w, 0.0)
        return 2 * power_w / (ocv + np.sqrt(disc)), ocv

    def soc_rate(self, soc, power_w):
        """dSOC/dt [1/s] and the chemical power OCV I [W]."""
        current, ocv = self.battery_current(soc, power_w)
        return -current / (3600.0 * self.vehicle.battery.capacity_ah), ocv * current
