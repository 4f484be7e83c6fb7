"""Low-level (deterministic) powertrain control (docs/model.md §13.2): from the supervisory command
and the driver's wheel-torque demand to actuator commands, every plant step, as a production hybrid
does it.

* Engine: on when the supervisory engine power request is above ``min_engine_request_w``;
  started by MG1 spinning it up (fuel flows once it passes the firing speed), stopped by fuel cut
  with MG1 bringing it to rest on the one-way clutch. Its operating point is on the optimal
  operating line (least fuel for the power), within the speeds MG1's speed range allows.
* The supervisory request and the engine's speed target move at bounded rates (a start or a
  new operating point is a ramp, not a step, of MG1's torque).
* MG1 holds the engine on its target speed: the target's rate plus a PI on the speed error is the
  engine acceleration asked, MG1's torque the one that gives it with the engine's torque (the ECU
  estimate: last step's) and the coupling inertia as feed-forward.
* MG2 gives the driver's wheel torque less what the engine side sends to the motor axis (the
  ring's reaction and the coupling inertia's share of the engine's acceleration).
* Braking: regeneration on MG2 within its envelope and the battery's charge limit, fading out at
  low speed; friction brakes make up the rest.
* Protections: the battery's discharge and charge power limits (``machines.battery_limits``:
  traction first) and its SOC floor; generator-brake engagement only near synchronous MG1 speed,
  release with MG1 taking the reaction first.
Every time a protection changes the supervisory request, the step sets an override flag.

:func:`low_level_step` is the sequence of these decisions, each an inlined helper. The helpers
the quasi-static model of the optimisers shares (the engine speed window, the regeneration fade
here; the engine's share at MG2 and the machines' electrical power in ``machines``) are their
only definitions.
"""

from typing import NamedTuple

from ..plant._jit import jit, jit_inline
from ..plant.electric_machine import MachineParams, torque_limit
from ..plant.engine import ENGINE_ON, EngineParams, cold_factor, friction_torque, max_torque
from ..plant.layout import C, S
from ..plant.lags import LagParams, lag_predict
from ..plant.maps import Curve, interp1
from ..plant.planetary import PlanetaryParams
from ..plant.transaxle import TransaxleParams
from .layout import K, OVERRIDE
from .machines import battery_limits

MG1_SPEED_MARGIN = 0.95  # keep MG1 inside 95 % of its speed limit
MG1_REACTION_SHARE = 0.85  # engine torque at most this share of what MG1 can react
SOC_FLOOR_HYSTERESIS = 0.03  # the forced engine stays on until the SOC is this far above its floor
WARM_UP_HYSTERESIS_K = 5.0  # a warmed-up engine is forced on again only this far below the threshold
POWER_SEARCH_POINTS = 16  # engine speeds tried when the operating line cannot give the power
ENGINE_AT_REST_RAD_S = 1.0  # below this a stopping engine is left to settle on the clutch
BLEND_MIN_SPEED_M_S = 0.5  # below this MG2 no longer fills the brakes' lag (it would push a stopped car)
ENGAGE_MAX_SLIP_RATE_RAD_S2 = 50.0  # the generator brake engages only while MG1's speed changes slower than this
LANDING_S = 0.15  # time constant of a stopping engine's last approach to rest
FUEL_CUT_TORQUE_NM = 5.0  # a stopping engine's fuel is cut once its torque is below this
HELD_BACK = OVERRIDE.engine_speedup_limited | OVERRIDE.charge_limited  # MG1 not giving the speed loop's torque


class LowLevelParams(NamedTuple):
    min_engine_request_w: float  # a supervisory request at or below this is engine off
    engine_max_power_w: float
    operating_line: Curve  # least-fuel engine speed [rad/s] over power [W]
    idle_speed_rad_s: float
    engine_max_speed_rad_s: float
    mg1_max_speed_rad_s: float
    speed_kp_per_s: float  # engine-speed loop: angular acceleration per rad/s of error
    speed_ki_per_s2: float
    speed_ramp_rad_s2: float  # how fast the engine speed target may move
    start_ramp_rad_s2: float  # ... while MG1 spins a starting engine up (and pulls a stopping one down)
    request_ramp_w_per_s: float  # how fast the supervisory power request moves to a new value
    mg1_slew_nm_per_s: float  # how fast the speed loop may move MG1's torque (protections move it at once)
    soc_engine_forced_on: float
    forced_charge_power_w: float
    regen_min_speed_m_s: float
    regen_full_speed_m_s: float
    warm_up_on_below_k: float  # a colder engine is held on (0: never)
    warm_up_power_w: float  # ... at least at this power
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
    brake_lag: LagParams
    brake_max_torque_nm: float
    transaxle: TransaxleParams


@jit
def controlled_plant(p):
    """The :class:`ControlledPlant` of the plant parameters ``p``."""
    return ControlledPlant(p.planetary, p.engine, p.mg1, p.mg2, p.driveline.wheel_radius_m, p.battery.accessory_power_w,
                           p.brakes.lag, p.brakes.max_torque_nm, p.transaxle)


# --- the parts of the control law the quasi-static model shares ------------------------------------
@jit
def engine_speed_window(lp, pp, w_mot):
    """(lowest, highest) engine speed [rad/s] that keeps MG1 within its speed margin at the MG2
    speed ``w_mot`` (omega_gen = a omega_eng - b omega_mot)."""
    mg1_limit = MG1_SPEED_MARGIN * lp.mg1_max_speed_rad_s
    return (pp.b * w_mot - mg1_limit) / pp.a, (pp.b * w_mot + mg1_limit) / pp.a


@jit
def regen_share(lp, speed):
    """Share of a braking demand that regeneration takes: fading to zero towards a stop."""
    fade = (speed - lp.regen_min_speed_m_s) / (lp.regen_full_speed_m_s - lp.regen_min_speed_m_s)
    return min(max(fade, 0.0), 1.0)


@jit
def achievable_engine_power(lp, p, tables, w_eng, w_mot, v_bus):
    """Engine power at a speed within its torque curve and what MG1 can react at the sun speed
    that engine speed gives (T_eng <= share a T_mg1_max)."""
    pp = p.planetary
    w_gen = pp.a * w_eng - pp.b * w_mot
    t_react = MG1_REACTION_SHARE * pp.a * torque_limit(p.mg1, tables, w_gen, v_bus)
    return w_eng * min(max_torque(p.engine, tables, w_eng), t_react)


def warming_up(cs):
    """Whether the low-level control holds the engine on to warm it up (a bool; for a stack of
    control states, one vehicle's per row, a bool array)."""
    return bool(cs[K.warming] > 0.0) if cs.ndim == 1 else cs[:, K.warming] > 0.0


@jit
def engine_torque_estimate(p, tables, x, fuel_on, t_eng_cmd):
    """The ECU's estimate of the engine's brake torque this step [N m]: its torque lag advanced by
    the command (a fuel cut leaves the friction and pumping loss at once)."""
    w_eng = x[S.omega_eng]
    warm_friction = friction_torque(p.engine, tables, w_eng)
    friction = warm_friction * cold_factor(p.engine, x[S.eng_temp])
    if not (fuel_on and x[S.eng_mode] == ENGINE_ON):
        return -friction
    t_des = min(max(t_eng_cmd, 0.0), max_torque(p.engine, tables, w_eng) - (friction - warm_friction))
    return lag_predict(p.engine.torque_lag, x, S.eng_lag, t_des + friction) - friction


# --- the steps of low_level_step ---------------------------------------------------------------------
@jit_inline
def engine_decision(lp, p, x, cs, power_request, wheel_demand, speed):
    """Engine on or off and its power request, with the SOC floor, warm-up and MG1's speed range
    as protections; returns (want_on, power_request, flags)."""
    flags = 0
    w_mot = x[S.omega_mot]
    want_on = power_request > lp.min_engine_request_w
    soc = x[S.soc]
    if soc < lp.soc_engine_forced_on:
        cs[K.forced_on] = 1.0
    elif soc > lp.soc_engine_forced_on + SOC_FLOOR_HYSTERESIS:
        cs[K.forced_on] = 0.0
    if cs[K.forced_on] > 0.0:
        # the engine carries the drive and recharges the battery until the SOC is back above its floor
        drive_power = max(wheel_demand * speed / p.wheel_radius_m, 0.0)
        forced = drive_power + lp.forced_charge_power_w
        if not want_on or power_request < forced:
            flags |= OVERRIDE.engine_forced_on
        want_on = True
        power_request = max(power_request, forced)
    if not want_on and p.planetary.b * abs(w_mot) > MG1_SPEED_MARGIN * lp.mg1_max_speed_rad_s:
        want_on = True  # an engine at rest would overspeed MG1
        power_request = max(power_request, 0.0)
        flags |= OVERRIDE.engine_off_refused if x[S.omega_eng] > ENGINE_AT_REST_RAD_S else OVERRIDE.engine_forced_on
    if not want_on and x[S.eng_mode] == ENGINE_ON and cs[K.engine_torque] > FUEL_CUT_TORQUE_NM:
        want_on, power_request = True, 0.0  # the engine's torque comes down before its fuel is cut: no torque step
    # warm-up: a cold engine runs (catalyst light-off, coolant) until it reaches its threshold, and is
    # forced on again only once it has cooled a margin below it
    temp = x[S.eng_temp]
    if temp < lp.warm_up_on_below_k - (0.0 if cs[K.warming] > 0.0 else WARM_UP_HYSTERESIS_K):
        cs[K.warming] = 1.0
    elif temp >= lp.warm_up_on_below_k:
        cs[K.warming] = 0.0
    if cs[K.warming] > 0.0:
        if not want_on or power_request < lp.warm_up_power_w:
            flags |= OVERRIDE.engine_warm_up
        want_on = True
        power_request = max(power_request, lp.warm_up_power_w)
    if power_request > lp.engine_max_power_w:
        power_request = lp.engine_max_power_w
        flags |= OVERRIDE.engine_power_limited
    return want_on, max(power_request, 0.0), flags


@jit
def most_power_speed(lp, p, tables, w_lo, w_hi, w_mot, v_bus):
    """The engine speed in [w_lo, w_hi] that gives the most power MG1 can hold: the lowest speed
    within 2 % of the most (the curve is flat where MG1's power limits it, and a lower speed leaves
    MG1 torque to spare)."""
    best_power = 0.0
    for i in range(POWER_SEARCH_POINTS + 1):
        w = w_lo + (w_hi - w_lo) * i / POWER_SEARCH_POINTS
        best_power = max(best_power, achievable_engine_power(lp, p, tables, w, w_mot, v_bus))
    for i in range(POWER_SEARCH_POINTS + 1):
        w = w_lo + (w_hi - w_lo) * i / POWER_SEARCH_POINTS
        if achievable_engine_power(lp, p, tables, w, w_mot, v_bus) >= 0.98 * best_power:
            return w
    return w_hi


@jit_inline
def engine_speed_target(lp, p, tables, x, cs, want_on, power_request, gen_brake_request, dt):
    """The engine's target speed: on the operating line within MG1's speed window (or the speed
    that gives the most power MG1 can hold), synchronous for the generator brake, moving at a
    bounded rate. Returns (target rad/s, generator-brake command, flags)."""
    pp = p.planetary
    flags = 0
    w_eng = x[S.omega_eng]
    w_mot = x[S.omega_mot]
    gb_cmd = 0.0
    w_target = 0.0
    gen_speed_before, cs[K.gen_speed] = cs[K.gen_speed], pp.a * w_eng - pp.b * w_mot
    if want_on:
        w_target = max(interp1(tables, lp.operating_line, power_request), lp.idle_speed_rad_s)
        w_lo, w_hi = engine_speed_window(lp, pp, w_mot)
        clipped = min(max(w_target, w_lo), w_hi, lp.engine_max_speed_rad_s)
        if abs(clipped - w_target) > 1e-9 and (clipped == w_lo or clipped == w_hi):
            flags |= OVERRIDE.engine_speed_limited
        w_target = clipped
        if achievable_engine_power(lp, p, tables, w_target, w_mot, x[S.v_term]) < power_request:
            # MG1 cannot react that much torque at the line's sun speed
            w_target = most_power_speed(lp, p, tables, max(lp.idle_speed_rad_s, w_lo),
                                        min(w_hi, lp.engine_max_speed_rad_s), w_mot, x[S.v_term])
            flags |= OVERRIDE.engine_power_limited
        if gen_brake_request:
            w_sync = pp.b * w_mot / pp.a  # engine speed with the sun gear at rest
            if lp.gen_brake_fitted and lp.idle_speed_rad_s <= w_sync <= lp.engine_max_speed_rad_s:
                w_target = w_sync
                w_gen = pp.a * w_eng - pp.b * w_mot
                settled = abs(w_gen - gen_speed_before) <= ENGAGE_MAX_SLIP_RATE_RAD_S2 * dt
                if cs[K.gb_engaged] > 0.0 or (abs(w_gen) < lp.gen_brake_engage_slip_rad_s and settled):
                    gb_cmd = 1.0  # near synchronous and not sweeping through it: no lock-up jolt
            else:
                flags |= OVERRIDE.gen_brake_refused
    elif gen_brake_request:
        flags |= OVERRIDE.gen_brake_refused
    cs[K.gb_engaged] = gb_cmd
    if gb_cmd == 0.0 and cs[K.gb_locked] > 0.0:
        w_target = w_eng  # the brake is releasing: the engine holds its speed until the sun turns
    # the target moves at a bounded rate from where the engine is, so that the speed loop never asks
    # MG1 for more than it has and a start or a stop is a ramp, not a step, of MG1 torque
    previous = cs[K.engine_target]
    if not (gb_cmd > 0.0) and (want_on or w_eng > ENGINE_AT_REST_RAD_S):
        if previous <= 0.0:
            previous = w_eng
        firing = x[S.eng_mode] == ENGINE_ON
        rate = lp.speed_ramp_rad_s2 if firing and want_on else lp.start_ramp_rad_s2
        fall = rate
        if not want_on:  # a stop lands softly on the one-way clutch: slower as the engine nears rest
            fall = min(rate, (max(previous, 0.0) + ENGINE_AT_REST_RAD_S) / LANDING_S)
        w_target = previous + min(max(w_target - previous, -fall * dt), rate * dt)
    cs[K.engine_target] = w_target
    return w_target, gb_cmd, flags


@jit_inline
def engine_speed_loop(lp, p, tables, x, cs, limits, want_on, locked, power_request, w_target, target_rate, dt):
    """The engine torque command on the line at the engine's actual speed, and the engine
    acceleration MG1 is to give it on its way to the target speed: the target's rate plus a PI on
    the speed error. Returns (engine torque command, that acceleration, whether the speed loop
    runs, flags); :func:`~.machines.mg1_torque_for` turns the acceleration into MG1's torque."""
    pp = p.planetary
    flags = 0
    w_eng = x[S.omega_eng]
    t_eng_cmd = 0.0
    if want_on and x[S.eng_mode] == ENGINE_ON:
        t_eng_cmd = min(power_request / max(w_eng, lp.idle_speed_rad_s), max_torque(p.engine, tables, w_eng))
    error = w_target - w_eng
    alpha = target_rate + lp.speed_kp_per_s * error + lp.speed_ki_per_s2 * cs[K.speed_integral]
    # MG1 must react the engine (J alpha = T_eng + a T_gen, T_gen >= -T_mg1_max) with a reserve,
    # and still slow it when the loop asks: else the engine runs away
    mg1_limit_now = limits.mg1_torque_max
    # (the slow-down it keeps room for is at most the target's own ramp: a large speed error must not
    # cut the engine's torque to nothing, the engine's power being what the driver is waiting for)
    mg1_reaction = MG1_REACTION_SHARE * pp.a * mg1_limit_now + pp.j_eng_eff * max(min(alpha, 0.0),
                                                                                  -lp.speed_ramp_rad_s2)
    if not locked and t_eng_cmd > max(mg1_reaction, 0.0):
        t_eng_cmd = max(mg1_reaction, 0.0)
        flags |= OVERRIDE.engine_power_limited
    if locked or (not want_on and w_eng < ENGINE_AT_REST_RAD_S):
        cs[K.speed_integral] = 0.0  # no speed control while the brake holds the sun or the engine rests
        return t_eng_cmd, 0.0, False, flags
    if cs[K.gb_locked] > 0.0:
        # the generator brake is releasing: MG1 takes the engine's reaction from it first (no speed change
        # yet, which would only load the brake and, through it, the wheels)
        cs[K.speed_integral] = 0.0
        return t_eng_cmd, 0.0, True, flags
    return t_eng_cmd, alpha, True, flags


@jit
def low_level_step(lp, p, tables, x, cs, limits, power_request, gen_brake_request, wheel_demand, speed, dt, cmd):
    """Write the actuator commands to ``cmd``; return the override flags of this step. ``p`` is the
    :func:`controlled_plant`, ``limits`` the plant's :func:`~hev_env.plant.core.operating_limits` at ``x``."""
    pp = p.planetary
    want_on, power_request, flags = engine_decision(lp, p, x, cs, power_request, wheel_demand, speed)
    previous_target = cs[K.engine_target]
    w_target, gb_cmd, f_target = engine_speed_target(lp, p, tables, x, cs, want_on, power_request,
                                                     gen_brake_request, dt)
    target_rate = (w_target - previous_target) / dt if previous_target > 0.0 and w_target > 0.0 else 0.0
    locked = cs[K.gb_locked] > 0.0 and gb_cmd > 0.0
    t_eng_cmd, alpha, controlled, f_loop = engine_speed_loop(lp, p, tables, x, cs, limits, want_on, locked,
                                                             power_request, w_target, target_rate, dt)
    cs[K.engine_torque] = engine_torque_estimate(p, tables, x, want_on, t_eng_cmd)
    # braking: regeneration takes its share (fading towards a stop), the friction brakes the rest; MG2
    # also gives what the brakes' hydraulic lag has not yet built up (or not yet released)
    regen_target = wheel_demand if wheel_demand >= 0.0 else wheel_demand * regen_share(lp, speed)
    wheel_target = regen_target
    if speed > BLEND_MIN_SPEED_M_S:
        wheel_target = wheel_demand + min(max(lag_predict(p.brake_lag, x, S.brake_lag, cs[K.brake_command]), 0.0),
                                          p.brake_max_torque_nm)
    # the machines: MG1 gives the engine its acceleration, MG2 the wheel target less what the engine side
    # gives the motor axis; both within the battery's limits
    t_gen, t_mot, engine_share, t_eng_cmd, t_mot_floor, f_battery = battery_limits(
        lp, p, tables, x, cs, limits, locked, controlled, alpha, wheel_target, t_eng_cmd, dt)
    if controlled and abs(t_gen) < limits.mg1_torque_max and not f_battery & HELD_BACK:
        cs[K.speed_integral] += (w_target - x[S.omega_eng]) * dt  # anti-windup: not while MG1 is held back
    # the friction brakes: what regeneration does not take, or cannot within the charge limit
    friction = 0.0
    if wheel_demand < 0.0:
        most_regen = (t_mot_floor + engine_share) / pp.drive_ratio
        friction = max(regen_target, most_regen) - wheel_demand
    cs[K.brake_command] = friction

    cmd[C.engine_torque_nm] = t_eng_cmd
    cmd[C.fuel_on] = 1.0 if want_on else 0.0
    cmd[C.mg1_torque_nm] = t_gen
    cmd[C.mg2_torque_nm] = t_mot
    cmd[C.gen_brake] = gb_cmd
    cmd[C.brake_torque_nm] = friction
    return flags | f_target | f_loop | f_battery
