"""The low-level control on its own: each decision of low_level_step against what it must do."""

import numpy as np
import pytest

import hev_env

from hev_env.control.layout import K, OVERRIDE
from hev_env.control.low_level import MG1_SPEED_MARGIN, engine_speed_window, low_level_step, regen_share
from hev_env.control.machines import electrical_power, engine_share_at_mg2
from hev_env.plant.engine import ENGINE_ON, friction_torque
from hev_env.plant.layout import C, S
from hev_env.plant.transaxle import transaxle_drag
from hev_env.units import RPM

DT = 0.01


def step(rig, x, request=0.0, gen_brake=False, demand=0.0, limits=None):
    limits = rig.limits(x) if limits is None else limits
    flags = low_level_step(rig.cp.low_level, rig.controlled, rig.tables, x, rig.cs, limits, request, gen_brake, demand,
                           x[S.speed], DT, rig.cmd)
    return flags, rig.cmd.copy()


def drag(rig, x, wheel_torque):
    """The transaxle's drag at the motor axis that MG2 makes up (docs/model.md §5.5)."""
    return transaxle_drag(rig.p.transaxle, rig.tables, rig.p.planetary.drive_ratio, x[S.omega_mot], wheel_torque)


def test_ev_the_engine_is_off_and_mg2_gives_the_wheel_torque_and_the_transaxle_losses(rig):
    x = rig.rolling(8.0)
    flags, cmd = step(rig, x, request=0.0, demand=300.0)
    assert flags == 0 and cmd[C.fuel_on] == 0.0 and cmd[C.engine_torque_nm] == 0.0 and cmd[C.mg1_torque_nm] == 0.0
    assert drag(rig, x, 300.0) < 0.0  # opposing the motion
    assert cmd[C.mg2_torque_nm] == pytest.approx(300.0 * rig.p.planetary.drive_ratio - drag(rig, x, 300.0))
    assert cmd[C.brake_torque_nm] == 0.0


def test_requests_at_or_below_the_threshold_are_engine_off(rig):
    x = rig.rolling(8.0)
    threshold = rig.cp.low_level.min_engine_request_w
    assert step(rig, x, request=threshold)[1][C.fuel_on] == 0.0
    assert step(rig, x, request=threshold + 1.0)[1][C.fuel_on] == 1.0


def test_regeneration_fades_out_towards_a_stop_and_the_brakes_take_the_rest(rig):
    lp, dr = rig.cp.low_level, rig.p.planetary.drive_ratio
    for speed, share in ((10.0, 1.0), (0.5 * (lp.regen_min_speed_m_s + lp.regen_full_speed_m_s), 0.5), (0.4, 0.0)):
        x = rig.rolling(speed)
        friction = 400.0 * (1.0 - share)
        x[S.brake_lag] = rig.cs[K.brake_command] = friction  # the brakes have built up their share
        assert regen_share(lp, speed) == pytest.approx(share)
        _, cmd = step(rig, x, demand=-400.0)
        # the transaxle's drag brakes too (MG2 gives that much less)
        assert cmd[C.mg2_torque_nm] == pytest.approx(-400.0 * share * dr - drag(rig, x, -400.0 * share))
        assert cmd[C.brake_torque_nm] == pytest.approx(friction)  # machines + brakes = demand


def test_mg2_gives_what_the_friction_brakes_lag_has_not_built_up(rig):
    """Blending: at the start of a braking that the brakes share, MG2 brakes for them until their
    hydraulic lag lets them: the wheel torque is the demand from the first step."""
    lp, p = rig.cp.low_level, rig.p
    speed = 0.5 * (lp.regen_min_speed_m_s + lp.regen_full_speed_m_s)
    x = rig.rolling(speed)
    _, cmd = step(rig, x, demand=-400.0)  # brakes at rest: commanded, not yet built
    assert cmd[C.brake_torque_nm] == pytest.approx(200.0)
    lag = p.brakes.lag
    predicted = lag.phi00 * x[S.brake_lag] + lag.gamma0 * 0.0  # last step's command was zero
    wheel = -400.0 + predicted
    assert cmd[C.mg2_torque_nm] == pytest.approx(wheel * p.planetary.drive_ratio - drag(rig, x, wheel))
    x[S.brake_lag] = lag.gamma0 * 200.0  # one step later
    _, cmd = step(rig, x, demand=-400.0)
    friction_next = lag.phi00 * x[S.brake_lag] + lag.gamma0 * 200.0
    wheel = -400.0 + friction_next
    assert cmd[C.mg2_torque_nm] == pytest.approx(wheel * p.planetary.drive_ratio - drag(rig, x, wheel))


def test_below_the_soc_floor_the_engine_is_forced_on_and_stays_on_until_the_soc_recovers(rig):
    floor = rig.cp.low_level.soc_engine_forced_on
    x = rig.rolling(5.0, soc=floor - 0.01)
    flags, cmd = step(rig, x, request=0.0, demand=100.0)
    assert flags & OVERRIDE.engine_forced_on and cmd[C.fuel_on] == 1.0 and rig.cs[K.forced_on] == 1.0
    x[S.soc] = floor + 0.01  # above the floor but within its hysteresis: still on
    assert step(rig, x, request=0.0)[1][C.fuel_on] == 1.0
    x[S.soc] = floor + 0.05
    assert step(rig, x, request=0.0)[1][C.fuel_on] == 0.0 and rig.cs[K.forced_on] == 0.0


def test_the_engine_speed_window_keeps_mg1_within_its_margin(rig):
    lp, pp = rig.cp.low_level, rig.p.planetary
    w_mot = 20.0 / rig.p.driveline.wheel_radius_m / pp.drive_ratio
    lo, hi = engine_speed_window(lp, pp, w_mot)
    limit = MG1_SPEED_MARGIN * lp.mg1_max_speed_rad_s
    assert pp.a * lo - pp.b * w_mot == pytest.approx(-limit) and pp.a * hi - pp.b * w_mot == pytest.approx(limit)


def test_a_running_engine_is_held_on_its_target_by_mg1_reacting_its_torque(rig):
    """In steady state (on target, no integral) MG1 reacts the engine: T_gen = -T_eng / a, and MG2
    is relieved by the ring's share b T_eng / a."""
    pp = rig.p.planetary
    x = rig.rolling(15.0, engine_rpm=2000.0)
    x[S.eng_mode] = ENGINE_ON
    friction = friction_torque(rig.p.engine, rig.tables, x[S.omega_eng])
    x[S.eng_lag] = 80.0 + friction  # the engine's combustion torque settled at 80 N m brake torque
    rig.cs[K.engine_target] = x[S.omega_eng]
    rig.cs[K.mg1_command] = -80.0 / pp.a  # and MG1 reacting it already
    lp = rig.cp.low_level._replace(speed_ramp_rad_s2=0.0)  # the target holds where it is
    limits = rig.limits(x)
    low_level_step(lp, rig.controlled, rig.tables, x, rig.cs, limits, 80.0 * x[S.omega_eng], False, 200.0,
                   x[S.speed], DT, rig.cmd)
    assert rig.cmd[C.engine_torque_nm] == pytest.approx(80.0)
    assert rig.cmd[C.mg1_torque_nm] == pytest.approx(-80.0 / pp.a)
    share = engine_share_at_mg2(pp, False, 80.0, -80.0 / pp.a)
    assert share == pytest.approx(80.0 * pp.b / pp.a)
    assert rig.cmd[C.mg2_torque_nm] == pytest.approx(200.0 * pp.drive_ratio - share - drag(rig, x, 200.0))


def test_the_generator_brake_engages_only_near_synchronous_speed(rig):
    pp = rig.p.planetary
    x = rig.rolling(25.0)
    w_sync = pp.b * x[S.omega_mot] / pp.a
    x[S.omega_eng] = w_sync + 300 * RPM / pp.a  # MG1 at 300 rpm
    x[S.eng_mode] = ENGINE_ON
    flags, cmd = step(rig, x, request=30000.0, gen_brake=True, demand=300.0)
    assert cmd[C.gen_brake] == 0.0 and not flags & OVERRIDE.gen_brake_refused  # moving towards it
    x[S.omega_eng] = w_sync
    _, cmd = step(rig, x, request=30000.0, gen_brake=True, demand=300.0)
    assert cmd[C.gen_brake] == 0.0  # MG1 swept from 300 rpm to rest in one step: locking now would jolt
    _, cmd = step(rig, x, request=30000.0, gen_brake=True, demand=300.0)
    assert cmd[C.gen_brake] == 1.0  # at rest and settled
    x2 = rig.rolling(3.0)  # synchronous engine speed below idle: refused
    flags, cmd = step(rig, x2, request=30000.0, gen_brake=True, demand=300.0)
    assert flags & OVERRIDE.gen_brake_refused and cmd[C.gen_brake] == 0.0


def test_the_discharge_limit_cuts_mg2(rig):
    x = rig.rolling(15.0)
    limits = rig.limits(x)._replace(discharge_limit_w=10000.0)
    flags, cmd = step(rig, x, demand=1500.0, limits=limits)
    assert flags & OVERRIDE.discharge_limited
    p_mot = electrical_power(rig.p.mg2, rig.tables, cmd[C.mg2_torque_nm], x[S.omega_mot], x[S.v_term])
    assert 0.0 < p_mot + rig.p.battery.accessory_power_w <= 10000.0 + 1e-6


def test_the_charge_limit_cuts_regeneration_and_the_brakes_take_it(rig):
    x = rig.rolling(20.0)
    limits = rig.limits(x)._replace(charge_limit_w=5000.0)
    flags, cmd = step(rig, x, demand=-2000.0, limits=limits)
    assert flags & OVERRIDE.charge_limited
    p_mot = electrical_power(rig.p.mg2, rig.tables, cmd[C.mg2_torque_nm], x[S.omega_mot], x[S.v_term])
    assert -5000.0 - 1e-6 <= p_mot + rig.p.battery.accessory_power_w < 0.0
    dr = rig.p.planetary.drive_ratio
    delivered = (cmd[C.mg2_torque_nm] + drag(rig, x, cmd[C.mg2_torque_nm] / dr)) / dr - cmd[C.brake_torque_nm]
    assert delivered == pytest.approx(-2000.0, rel=2e-3)


def test_stopping_the_engine_at_speed_is_refused_when_mg1_would_overspeed(rig):
    lp, pp = rig.cp.low_level, rig.p.planetary
    fast = (MG1_SPEED_MARGIN * lp.mg1_max_speed_rad_s / pp.b + 1.0) * pp.drive_ratio * rig.p.driveline.wheel_radius_m
    x = rig.rolling(fast, engine_rpm=3000.0)
    flags, cmd = step(rig, x, request=0.0, demand=100.0)
    assert flags & OVERRIDE.engine_off_refused and cmd[C.fuel_on] == 1.0
    assert np.isfinite(cmd).all()


@pytest.mark.parametrize("vehicle", ["escape_hybrid_2005", "prius_2010"])
def test_an_engine_that_starts_just_below_its_warm_up_threshold_is_held_on(vehicle):
    """docs/model.md §13.2: below the threshold the engine is held on; the 5 K margin applies
    only to a warm engine that has cooled again. Just above it, the engine is free."""
    from hev_env.simulation import DriveSession

    v = hev_env.load_vehicle(vehicle)
    threshold = v.control.warm_up_engine_on_below_c
    below = DriveSession(v, hev_env.load_cycle("stop_and_go"), engine_temp_c=threshold - 2.0)
    above = DriveSession(v, hev_env.load_cycle("stop_and_go"), engine_temp_c=threshold + 1.0)
    assert below.inputs().warm_up and not above.inputs().warm_up
    below.step(0.0, False)  # the controller asks for the engine off: it runs anyway
    assert below.inputs().engine_on and below.inputs().warm_up
