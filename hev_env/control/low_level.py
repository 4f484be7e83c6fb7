"""Low-level (deterministic) powertrain control: from the supervisory command and the driver's
wheel-torque demand to actuator commands, every plant step, as a production hybrid does it.

* Engine: on when the supervisory engine power request is above a small threshold; started by
  MG1 spinning it up (fuel flows once it passes the firing speed), stopped by fuel cut with MG1
  bringing it to rest on the one-way clutch. Its operating point is on the optimal operating line
  (least fuel for the power), within the speeds MG1's speed range allows.
* MG1 holds the engine on its target speed: a PI on the speed error with the engine's torque
  (the ECU estimate: last step's) as feed-forward, through a = (1 + rho)/rho.
* MG2 gives the driver's wheel torque less what the engine sends through the ring.
* Braking: regeneration on MG2 within its envelope and the battery's charge limit, fading out at
  low speed; friction brakes make up the rest.
* Protections: the battery's discharge and charge power limits and its SOC floor; generator-brake
  engagement only near synchronous MG1 speed, release with MG1 taking the reaction first.
Every time a protection changes the supervisory request, the step sets an override flag.
"""

from typing import NamedTuple

from ..plant._jit import jit
from ..plant.electric_machine import MachineParams, power_loss, torque_limit
from ..plant.engine import ENGINE_ON, EngineParams, max_torque
from ..plant.layout import (
    C_BRAKE_TORQUE, C_ENGINE_TORQUE, C_FUEL_ON, C_GEN_BRAKE, C_MG1_TORQUE, C_MG2_TORQUE,
    S_ENG_MODE, S_OMEGA_ENG, S_OMEGA_MOT, S_SOC, S_V_TERM,
)
from ..plant.maps import Curve, interp1
from ..plant.planetary import PlanetaryParams
from .layout import (
    K_ENGINE_TARGET, K_ENGINE_TORQUE, K_FORCED_ON, K_GB_ENGAGED, K_GB_LOCKED, K_SPEED_INTEGRAL,
    OVERRIDE_CHARGE_LIMITED, OVERRIDE_DISCHARGE_LIMITED, OVERRIDE_ENGINE_FORCED_ON,
    OVERRIDE_ENGINE_OFF_REFUSED, OVERRIDE_ENGINE_POWER_LIMITED, OVERRIDE_ENGINE_SPEED_LIMITED,
    OVERRIDE_GEN_BRAKE_REFUSED,
)

MG1_SPEED_MARGIN = 0.95  # keep MG1 inside 95 % of its speed limit
MG1_REACTION_SHARE = 0.85  # engine torque at most this share of what MG1 can react
SOC_FLOOR_HYSTERESIS = 0.03  # the forced engine stays on until the SOC is this far above its floor
POWER_SEARCH_POINTS = 16  # engine speeds tried when the operating line cannot give the power
ENGINE_AT_REST_RAD_S = 5.0  # below this a stopping engine is left to settle on the clutch


class LowLevelParams(NamedTuple):
    engine_on_power_w: float
    engine_max_power_w: float
    operating_line: Curve  # least-fuel engine speed [rad/s] over power [W]
    idle_speed_rad_s: float
    engine_max_speed_rad_s: float
    mg1_max_speed_rad_s: float
    speed_kp_per_s: float  # engine-speed loop: angular acceleration per rad/s of error
    speed_ki_per_s2: float
    speed_ramp_rad_s2: float  # how fast the engine speed target may move
    soc_engine_forced_on: float
    forced_charge_power_w: float
    regen_min_speed_m_s: float
    regen_full_speed_m_s: float
    gen_brake_fitted: bool
    gen_brake_engage_slip_rad_s: float


class ControlledPlant(NamedTuple):
    """The plant parameters the low-level control reads: a tuple smaller than the whole plant's,
    as a call copies every number of its arguments."""

    planetary: PlanetaryParams
    engine: EngineParams
    mg1: MachineParams
    mg2: MachineParams
    wheel_radius_m: float
    accessory_power_w: float


@jit
def controlled_plant(p):
    """The :class:`ControlledPlant` of the plant parameters ``p``."""
    return ControlledPlant(p.planetary, p.engine, p.mg1, p.mg2, p.driveline.wheel_radius_m, p.battery.accessory_power_w)


@jit
def electrical_power(m, tables, torque, omega, v_bus):
    """Quasi-static electrical power of a machine [W], + drawn from the bus."""
    return torque * omega + power_loss(m, tables, omega, torque, v_bus)


@jit
def torque_for_power(m, tables, torque, omega, v_bus, power_target):
    """Scale ``torque`` down (same sign) until the machine's electrical power is at most
    ``power_target`` in the direction it flows (two passes; losses make each pass conservative)."""
    for _ in range(2):
        power = electrical_power(m, tables, torque, omega, v_bus)
        if power_target == 0.0 or power * power_target <= 0.0:
            return 0.0
        if abs(power) <= abs(power_target):
            return torque
        torque *= power_target / power
    return torque


@jit
def achievable_engine_power(lp, p, tables, w_eng, w_mot, v_bus):
    """Engine power at a speed within its torque curve and what MG1 can react at the sun speed
    that engine speed gives (T_eng <= share a T_mg1_max)."""
    pp = p.planetary
    w_gen = pp.a * w_eng - pp.b * w_mot
    t_react = MG1_REACTION_SHARE * pp.a * torque_limit(p.mg1, tables, w_gen, v_bus)
    return w_eng * min(max_torque(p.engine, tables, w_eng), t_react)


@jit
def low_level_step(lp, p, tables, x, cs, limits, power_request, gen_brake_request, wheel_demand, speed, dt, cmd):
    """Write the actuator commands to ``cmd``; return the override flags of this step. ``p`` is the
    :func:`controlled_plant`, ``limits`` the plant's :func:`~hev_env.plant.core.operating_limits` at ``x``."""
    pp = p.planetary
    flags = 0
    w_eng = x[S_OMEGA_ENG]
    w_mot = x[S_OMEGA_MOT]
    w_gen = pp.a * w_eng - pp.b * w_mot
    v_bus = x[S_V_TERM]
    dis_limit, chg_limit = limits.discharge_limit_w, limits.charge_limit_w
    mg1_limit = MG1_SPEED_MARGIN * lp.mg1_max_speed_rad_s

    # engine on / off, with the SOC floor and MG1's speed range as protections
    want_on = power_request > lp.engine_on_power_w
    soc = x[S_SOC]
    if soc < lp.soc_engine_forced_on:
        cs[K_FORCED_ON] = 1.0
    elif soc > lp.soc_engine_forced_on + SOC_FLOOR_HYSTERESIS:
        cs[K_FORCED_ON] = 0.0
    if cs[K_FORCED_ON] > 0.0:
        # the engine carries the drive and recharges the battery until the SOC is back above its floor
        drive_power = max(wheel_demand * speed / p.wheel_radius_m, 0.0)
        forced = drive_power + lp.forced_charge_power_w
        if not want_on or power_request < forced:
            flags |= OVERRIDE_ENGINE_FORCED_ON
        want_on = True
        power_request = max(power_request, forced)
    if not want_on and pp.b * abs(w_mot) > mg1_limit:  # engine at rest would overspeed MG1
        want_on = True
        power_request = max(power_request, 0.0)
        flags |= OVERRIDE_ENGINE_OFF_REFUSED if w_eng > ENGINE_AT_REST_RAD_S else OVERRIDE_ENGINE_FORCED_ON
    if power_request > lp.engine_max_power_w:
        power_request = lp.engine_max_power_w
        flags |= OVERRIDE_ENGINE_POWER_LIMITED
    power_request = max(power_request, 0.0)

    # engine target speed: the operating line, within MG1's speed range, or synchronous for the brake
    gb_cmd = 0.0
    w_target = 0.0
    if want_on:
        w_target = max(interp1(tables, lp.operating_line, power_request), lp.idle_speed_rad_s)
        w_lo = (pp.b * w_mot - mg1_limit) / pp.a
        w_hi = (pp.b * w_mot + mg1_limit) / pp.a
        clipped = min(max(w_target, w_lo), w_hi, lp.engine_max_speed_rad_s)
        if abs(clipped - w_target) > 1e-9 and (clipped == w_lo or clipped == w_hi):
            flags |= OVERRIDE_ENGINE_SPEED_LIMITED
        w_target = clipped
        if achievable_engine_power(lp, p, tables, w_target, w_mot, v_bus) < power_request:
            # the line's speed cannot deliver the request (MG1 cannot react that much torque at
            # that sun speed): go to the speed that gives the most power MG1 can hold
            # (the lowest speed within 2 % of the most: the curve is flat where MG1's power limits
            # it, and a lower speed leaves MG1 torque to spare)
            lo = max(lp.idle_speed_rad_s, w_lo)
            hi = min(w_hi, lp.engine_max_speed_rad_s)
            best_power = 0.0
            for i in range(POWER_SEARCH_POINTS + 1):
                best_power = max(best_power, achievable_engine_power(lp, p, tables, lo + (hi - lo) * i / POWER_SEARCH_POINTS,
                                                                     w_mot, v_bus))
            for i in range(POWER_SEARCH_POINTS + 1):
                w = lo + (hi - lo) * i / POWER_SEARCH_POINTS
                if achievable_engine_power(lp, p, tables, w, w_mot, v_bus) >= 0.98 * best_power:
                    w_target = w
                    break
            flags |= OVERRIDE_ENGINE_POWER_LIMITED
        if gen_brake_request:
            w_sync = pp.b * w_mot / pp.a  # engine speed with the sun gear at rest
            if lp.gen_brake_fitted and lp.idle_speed_rad_s <= w_sync <= lp.engine_max_speed_rad_s:
                w_target = w_sync
                if cs[K_GB_ENGAGED] > 0.0 or abs(w_gen) < lp.gen_brake_engage_slip_rad_s:
                    gb_cmd = 1.0
            else:
                flags |= OVERRIDE_GEN_BRAKE_REFUSED
    elif gen_brake_request:
        flags |= OVERRIDE_GEN_BRAKE_REFUSED
    cs[K_GB_ENGAGED] = gb_cmd
    # the target moves at a bounded rate, so that the speed loop never asks MG1 for more than it has
    if want_on and not (gb_cmd > 0.0):
        previous = cs[K_ENGINE_TARGET] if cs[K_ENGINE_TARGET] > 0.0 else max(w_eng, lp.idle_speed_rad_s)
        step = lp.speed_ramp_rad_s2 * dt
        w_target = previous + min(max(w_target - previous, -step), step)
    cs[K_ENGINE_TARGET] = w_target
    locked = cs[K_GB_LOCKED] > 0.0 and gb_cmd > 0.0

    # engine torque on the line at its actual speed
    t_eng_cmd = 0.0
    if want_on and x[S_ENG_MODE] == ENGINE_ON:
        t_eng_cmd = min(power_request / max(w_eng, lp.idle_speed_rad_s), max_torque(p.engine, tables, w_eng))
    # the engine-speed loop's demanded angular acceleration of the engine
    error = w_target - w_eng
    alpha = lp.speed_kp_per_s * error + lp.speed_ki_per_s2 * cs[K_SPEED_INTEGRAL]
    # MG1 must react the engine (J alpha = T_eng + a T_gen, T_gen >= -T_mg1_max) with a reserve,
    # and still slow it when the loop asks: else the engine runs away. The engine torque is held
    # to what MG1 can hold at its speed.
    mg1_limit_now = limits.mg1_torque_max
    mg1_reaction = MG1_REACTION_SHARE * pp.a * mg1_limit_now + pp.j_eng_eff * min(alpha, 0.0)
    if not locked and t_eng_cmd > max(mg1_reaction, 0.0):
        t_eng_cmd = max(mg1_reaction, 0.0)
        flags |= OVERRIDE_ENGINE_POWER_LIMITED
    t_eng = cs[K_ENGINE_TORQUE]

    # MG1: engine-speed control (none while the brake holds the sun or the engine rests)
    if locked or (not want_on and w_eng < ENGINE_AT_REST_RAD_S):
        cs[K_SPEED_INTEGRAL] = 0.0
        t_gen = 0.0
    else:
        t_gen = (pp.j_eng_eff * alpha - t_eng) / pp.a
        if abs(t_gen) < mg1_limit_now:  # anti-windup: integrate only while MG1 is not at its limit
            cs[K_SPEED_INTEGRAL] += error * dt
        t_gen = min(max(t_gen, -mg1_limit_now), mg1_limit_now)

    # MG2: the driver's wheel torque less the engine's share through the ring
    dr = pp.drive_ratio
    engine_share = t_eng * pp.b / pp.a if locked else -pp.b * t_gen  # at the MG2 shaft
    wheel_target = wheel_demand
    if wheel_demand < 0.0:  # braking: regeneration fades out towards a stop
        fade = (speed - lp.regen_min_speed_m_s) / (lp.regen_full_speed_m_s - lp.regen_min_speed_m_s)
        wheel_target = wheel_demand * min(max(fade, 0.0), 1.0)
    t_mot = wheel_target * dr - engine_share
    t_lim = limits.mg2_torque_max
    t_mot = min(max(t_mot, -t_lim), t_lim)

    # battery power protection
    p_gen = electrical_power(p.mg1, tables, t_gen, w_gen, v_bus)
    p_mot = electrical_power(p.mg2, tables, t_mot, w_mot, v_bus)
    if p_gen + p_mot + p.accessory_power_w > dis_limit and p_mot > 0.0:
        t_mot = torque_for_power(p.mg2, tables, t_mot, w_mot, v_bus, max(dis_limit - p_gen - p.accessory_power_w, 0.0))
        flags |= OVERRIDE_DISCHARGE_LIMITED
    elif p_gen + p_mot + p.accessory_power_w < -chg_limit:
        if p_mot < 0.0:
            t_mot = torque_for_power(p.mg2, tables, t_mot, w_mot, v_bus, min(-chg_limit - p_gen - p.accessory_power_w, 0.0))
        p_mot = electrical_power(p.mg2, tables, t_mot, w_mot, v_bus)
        if p_gen + p_mot + p.accessory_power_w < -chg_limit and t_eng_cmd > 0.0:
            # the engine charges faster than the battery accepts: ask it for less
            excess = -chg_limit - (p_gen + p_mot + p.accessory_power_w)
            t_eng_cmd = max(t_eng_cmd - excess / max(w_eng, lp.idle_speed_rad_s), 0.0)
        flags |= OVERRIDE_CHARGE_LIMITED

    # friction brakes make up what the machines do not give
    brake = 0.0
    if wheel_demand < 0.0:
        achieved = (t_mot + engine_share) / dr
        brake = max(achieved - wheel_demand, 0.0)

    cmd[C_ENGINE_TORQUE] = t_eng_cmd
    cmd[C_FUEL_ON] = 1.0 if want_on else 0.0
    cmd[C_MG1_TORQUE] = t_gen
    cmd[C_MG2_TORQUE] = t_mot
    cmd[C_GEN_BRAKE] = gb_cmd
    cmd[C_BRAKE_TORQUE] = brake
    return flags
