"""ECMS, dynamic programming and the benchmark, on short cycles (the full benchmark is a script)."""

import itertools
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hev_agents
import hev_env
from hev_agents.benchmark import DP_TOLERANCE_PCT, ROW_KEYS, _aggregate, _row, flags, run_benchmark
from hev_agents.cli import main
from hev_agents.dp import DPConfig, DynamicProgramming, replay, solve
from hev_agents.ecms import ECMS, load_ecms_config
from hev_agents.learned import SHIPPED_POLICY
from hev_env.control.quasi_static import QuasiStaticModel
from hev_env.errors import ConfigError
from hev_env.simulation import DriveSession

SHORT = "stop_and_go"
COARSE = DPConfig(soc_step=0.005, power_levels=10)
WARM = {"engine_temp_c": 90.0}  # the short cycle is shorter than a warm-up: compare the controllers warm


def test_quasi_static_model_balances_the_powers():
    """EV cruise: battery power = wheel power / (machine and transaxle efficiency) + accessories;
    split: the engine covers the wheels and the battery takes the rest."""
    m = QuasiStaticModel(hev_env.load_vehicle())
    ev = m.evaluate(15.0, 0.0, 0.0, np.array([0.0, 20000.0]), np.array([False, False]))
    wheel_w = m.tractive_power(15.0, 0.0)
    assert ev.feasible.all()
    assert wheel_w < ev.battery_power_w[0] - m.vehicle.battery.accessory_power_w < 1.35 * wheel_w
    assert ev.fuel_kg_s[0] == 0.0 and ev.fuel_kg_s[1] > 0.0
    assert ev.battery_power_w[1] < 0.0  # 20 kW of engine against ~7 kW at the wheels: charging


def test_quasi_static_model_prices_a_cold_engine_and_the_coulombic_loss():
    """A cold engine burns more for the same power (its friction, 1.93x the warm map's at 22 C,
    adds some 10 % to the brake torque at 15 kW), nothing extra once warm; a charging current
    stores only its coulombic share."""
    m = QuasiStaticModel(hev_env.load_vehicle())
    powers, par = np.array([15000.0]), np.array([False])
    fuel = [m.evaluate(12.0, 0.0, 0.0, powers, par, engine_temp_k=t + 273.15).fuel_kg_s[0] for t in (22.0, 50.0, 90.0)]
    warm = m.evaluate(12.0, 0.0, 0.0, powers, par).fuel_kg_s[0]
    assert fuel[0] > fuel[1] > fuel[2] == warm
    assert 1.02 < fuel[0] / warm < 1.3
    rate_dis, _ = m.soc_rate(0.6, np.array([10000.0]))
    rate_chg, _ = m.soc_rate(0.6, np.array([-10000.0]))
    current, _ = m.battery_current(0.6, np.array([-10000.0]))
    assert rate_chg[0] == pytest.approx(-m.coulombic_efficiency * current[0] / (3600 * m.capacity_ah))
    assert rate_dis[0] < 0 < rate_chg[0] and m.coulombic_efficiency < 1.0


def test_ecms_is_charge_sustaining():
    m = hev_env.simulate("escape_hybrid_2005", SHORT, ECMS(), **WARM).metrics
    assert abs(m["soc_final"] - m["soc_initial"]) <= 0.02
    assert m["speed_error_rms_mps"] < 0.3


def test_ecms_beats_the_rule_on_the_udds():
    rule = hev_env.simulate("escape_hybrid_2005", "udds", "rule", **WARM).metrics
    ecms = hev_env.simulate("escape_hybrid_2005", "udds", "ecms", **WARM).metrics
    assert ecms["soc_corrected_l_per_100km"] < rule["soc_corrected_l_per_100km"]


def test_ecms_start_stop_hysteresis_cuts_engine_starts():
    """Without the start / stop thresholds the engine follows every flip of the instantaneous
    cost and chatters; with them it starts about as often as the DP plan."""
    ecms = hev_env.simulate("escape_hybrid_2005", SHORT, "ecms", **WARM).metrics
    bare = ECMS(load_ecms_config(overrides={"start_penalty_g": 0.0, "stop_penalty_g": 0.0}))
    chatter = hev_env.simulate("escape_hybrid_2005", SHORT, bare, **WARM).metrics
    assert ecms["engine_starts"] <= 10
    assert chatter["engine_starts"] > 3 * ecms["engine_starts"]


def test_ecms_config_is_validated():
    with pytest.raises(ConfigError, match="stop_penalty_g"):
        load_ecms_config(overrides={"stop_penalty_g": -0.1})
    with pytest.raises(ConfigError, match="soc_integral_gain"):
        load_ecms_config(overrides={"soc_integral_gain": "fast"})


def _tiny_cycle(tmp_path):
    """A 5 s launch to 6 m/s and a cruise: few enough steps to enumerate every control sequence."""
    path = tmp_path / "tiny.csv"
    path.write_text("time_s,speed_mps\n0,0\n3,4.5\n5,6\n")
    return hev_env.load_cycle(path)


def test_dp_is_the_optimum_of_its_stages(tmp_path):
    """On a problem small enough to enumerate (5 steps, 7 controls, three engine states): the
    DP's plan costs what the best of all 7^5 control sequences costs, each sequence run forward
    through the same stages without a grid, to within the grid's interpolation."""
    grid = DPConfig(soc_min=0.5, soc_max=0.7, soc_step=0.001, power_levels=3, candidate_min_power_w=8000.0)
    sol = solve(hev_env.load_vehicle(), _tiny_cycle(tmp_path), grid=grid, iterate=False, engine_temp_c=90.0)
    stages, n, size = sol.stages, sol.stages.n, sol.stages.candidates.size
    assert (n, size) == (5, 7)
    dummy = np.zeros((stages.soc_grid.size, 3))
    best = np.inf
    for seq in itertools.product(range(size), repeat=n):
        soc, on, fuel = 0.6, 0, 0.0
        for k, u in enumerate(seq):
            f, nxt, _, ok = stages.stage(k, soc, dummy)
            if not ok[u]:
                break
            fuel, soc, on = fuel + f[on, u], nxt[on, u], int(stages.state_after[u])
        else:
            best = min(best, fuel + grid.final_soc_penalty_kg * abs(soc - 0.6))
    planned = sol.plan.total_fuel_kg + grid.final_soc_penalty_kg * abs(sol.plan.soc[-1] - 0.6)
    assert np.isfinite(best)
    assert planned == pytest.approx(best, rel=2e-3, abs=2e-6)


@pytest.mark.parametrize("engine_temp_c", [33.0, 38.5])
def test_dp_is_the_optimum_of_its_stages_through_a_warm_up(tmp_path, engine_temp_c):
    """The same enumeration from a cold engine: each sequence run forward with the engine's
    temperature as the lumped thermal model takes it, off the temperature grid, the hold ending
    where the engine reaches the threshold (engine off allowed from the next step). The DP, with
    the temperature a state on its points, plans the best of them. From 38.5 C the grid is the
    start and the threshold alone, and some sequences release the hold and some do not."""
    grid = DPConfig(soc_min=0.5, soc_max=0.7, soc_step=0.001, power_levels=3, candidate_min_power_w=8000.0)
    vehicle = hev_env.load_vehicle("prius_2010")
    sol = solve(vehicle, _tiny_cycle(tmp_path), grid=grid, iterate=False, engine_temp_c=engine_temp_c)
    stages, n, size = sol.stages, sol.stages.n, sol.stages.candidates.size
    threshold = vehicle.control.warm_up_engine_on_below_c
    points = max(int(np.ceil((threshold - engine_temp_c) / grid.warm_up_temp_step_k)) + 1, 2)
    assert stages.warm_steps == n and sol.warm_cost_to_go.shape == (n + 1, stages.soc_grid.size, 3, points)
    dummy = np.zeros((stages.soc_grid.size, 3, points))
    best, released = np.inf, set()
    for seq in itertools.product(range(size), repeat=n):
        soc, e, temp, fuel, held = 0.6, 0, engine_temp_c, 0.0, True
        for k, u in enumerate(seq):
            f, nxt, temps, _, ok = stages.warm_stage(k, soc, temp, held, dummy)
            if not ok[u]:
                break
            fuel, soc = fuel + f[e, u], nxt[e, u]
            if held:
                temp = temps[e, u]
                held = temp < threshold
            e = int(stages.state_after[u])
        else:
            best = min(best, fuel + grid.final_soc_penalty_kg * abs(soc - 0.6))
            released.add(not held)
    assert released == ({False, True} if engine_temp_c > 38.0 else {False})
    planned = sol.plan.total_fuel_kg + grid.final_soc_penalty_kg * abs(sol.plan.soc[-1] - 0.6)
    assert np.isfinite(best)
    assert planned == pytest.approx(best, rel=2e-3, abs=2e-6)


def test_the_recursion_prices_a_grid_point_as_the_policy_does():
    """The compiled recursion (its minimum kept as it goes, the warm-up phase's SOC points shared
    by its temperature points) and the policy's stage (``StageModel.stage``, ``warm_stage``) are
    one computation: at grid points of both phases the cost-to-go is the least fuel plus
    cost-to-go the policy sees over every control, from every engine state it is solved for."""
    vehicle = hev_env.load_vehicle("prius_2010")
    sol = solve(vehicle, hev_env.load_cycle("udds"), iterate=False)
    st, warm = sol.stages, sol.stages.warm_tables()
    n, k_warm, nt = st.n, st.warm_steps, warm.temp_grid_k.size
    checked = 0
    for k in (k_warm, k_warm + 1, n // 2, n - 2):  # after the phase
        for i in (0, 37, 200, 399):
            _, _, total, _ = st.stage(k, st.soc_grid[i], sol.cost_to_go[k + 1])
            assert np.array_equal(sol.cost_to_go[k, i], total.min(axis=1))
            checked += 3
    for k in (0, 1, 30, k_warm - 1):  # in it: every temperature point solved at that step
        lo, hi = warm.reach[k]
        for i in (0, 37, 200, 399):
            for j in [*range(lo, hi + 1), nt - 1]:
                held = j < nt - 1
                _, _, _, total, _ = st.warm_stage(k, st.soc_grid[i], st.warm_temp_grid_c[j], held,
                                                  sol.warm_cost_to_go[k + 1])
                for e in range(1 if held and k > 0 else 0, 3):
                    assert sol.warm_cost_to_go[k, i, e, j] == pytest.approx(total[e].min(), rel=1e-12)
                    checked += 1
    assert checked > 100


def test_the_warm_up_phase_heats_the_engine_as_the_plant_does():
    """A held engine's fuel is the quasi-static model's at its temperature and its next
    temperature the plant's lumped thermal model's (``engine_thermal.engine_temperature_step``)
    with that fuel and the engine's power (at least the warm-up power); engine off is allowed
    only once released; the phase spans the longest hold (the warm-up power at a standstill, a
    quarter more), and a warm engine has none."""
    from hev_agents.dp_stages import SPLIT
    from hev_env.control.warm_up import warm_up_duration_s
    from hev_env.plant.engine_thermal import engine_temperature_step
    from hev_env.units import KELVIN

    vehicle = hev_env.load_vehicle("prius_2010")
    longer = solve(vehicle, hev_env.load_cycle("udds"), iterate=False)
    assert longer.stages.warm_steps == int(np.ceil(1.25 * warm_up_duration_s(vehicle, 25.0, 25.0))) < longer.stages.n
    sol = solve(vehicle, hev_env.load_cycle(SHORT), iterate=False)
    st = sol.stages
    grid_c = st.warm_temp_grid_c
    assert grid_c[0] == 25.0 and grid_c[-1] == vehicle.control.warm_up_engine_on_below_c
    k, soc, temp_c = 45, 0.6, float(grid_c[2])  # (at rest, on a temperature point)
    fuel, _, temps, _, ok = st.warm_stage(k, soc, temp_c, True, sol.warm_cost_to_go[k + 1])
    model = st.model.evaluate(st.speed[k], st.accel[k], st.grade[k], st.candidates.power_w, st.candidates.parallel,
                              engine_temp_k=temp_c + KELVIN)
    thermal, lhv = st.model.params.engine.thermal, st.model.lhv
    floor = vehicle.control.warm_up_power_w
    running = np.flatnonzero(st.on_u & ok)
    assert running.size > 10 and not ok[~st.on_u].any()  # held: never off
    for u in running:  # (running on: no correction before a replay)
        assert fuel[SPLIT, u] == pytest.approx(model.fuel_kg_s[u] * st.dt, rel=1e-12)
        want = engine_temperature_step(thermal, temp_c + KELVIN, fuel[SPLIT, u] / st.dt * lhv,
                                       max(st.candidates.power_w[u], floor), 25.0 + KELVIN, st.dt) - KELVIN
        assert temps[SPLIT, u] == pytest.approx(want, abs=1e-9)
    assert temps[SPLIT, running].max() > temp_c + 0.1  # (the heat is not negligible)
    _, _, _, _, ok = st.warm_stage(k, soc, 41.0, False, sol.warm_cost_to_go[k + 1])
    assert ok[~st.on_u].any()  # released: the engine may stop
    warm = solve(vehicle, hev_env.load_cycle(SHORT), iterate=False, **WARM)
    assert warm.stages.warm_steps == 0 and warm.warm_cost_to_go is None


def test_the_dp_plans_the_warm_up():
    """With the engine's temperature in its state the DP weighs warming the engine sooner: on
    the Prius's cold stop-and-go test its optimum is well below that of the DP without it (the
    engine's temperature per step from its last replay), the hold it plans is the one the plant
    then applies, and every temperature the plant's engine passes while held lies within the
    phase's reach (the temperature points the recursion solves)."""
    import dataclasses

    from hev_agents.dp import load_dp_config

    vehicle, cycle = hev_env.load_vehicle("prius_2010"), hev_env.load_cycle(SHORT)
    grid = load_dp_config()
    with_state = solve(vehicle, cycle, grid=grid)
    without = solve(vehicle, cycle, grid=dataclasses.replace(grid, warm_up_temp_step_k=0.0))
    assert with_state.fuel_to(0.6) < 0.99 * without.fuel_to(0.6)
    assert abs(int(with_state.plan.warm_up.sum()) - int(with_state.replay.warm_up.sum())) <= 2
    st = with_state.stages
    reach, points = st.warm_tables().reach, st.warm_temp_grid_c
    held = np.flatnonzero(with_state.replay.warm_up[:st.warm_steps])
    assert held.size > 30
    for k in held:
        assert points[reach[k, 0]] <= with_state.replay.engine_temp_c[k] <= points[reach[k, 1] + 1]
    # the ordinary recursion skips the phase, whose own table stands in there
    k_warm = st.warm_steps
    assert 0 < k_warm <= st.n and np.isnan(with_state.cost_to_go[:k_warm]).all()
    assert np.isfinite(with_state.cost_to_go[k_warm:]).any(axis=(1, 2)).all()


@pytest.mark.parametrize("vehicle", ["escape_hybrid_2005", "prius_2010"])
def test_dp_plan_agrees_with_its_replay_in_the_plant(vehicle):
    """The yardstick's first promise: the plan's fuel and final SOC are what the full plant gives
    when it drives the plan's policy (within 0.5 % and 0.005), from a cold engine."""
    sol = solve(hev_env.load_vehicle(vehicle), hev_env.load_cycle(SHORT))
    chosen = sol.chosen
    assert abs(chosen.fuel_gap) < 0.005 and abs(chosen.soc_gap) < 0.005
    assert chosen.planned_soc_final == pytest.approx(0.6, abs=0.002)
    assert sol.replay.soc[-1] == pytest.approx(0.6, abs=0.005)


def test_near_ties_go_to_the_engine_power_of_the_step_before():
    from hev_agents.dp import _nearest_tie
    from hev_env.control import CandidateSet

    c = CandidateSet.build(40e3, True, 4, 10e3)  # EV; split 10, 20, 30, 40 kW; parallel the same
    total = np.array([5.0, 1.0, 1.004, 1.002, 1.0001, 9.0, 9.0, 9.0, 1.0002])  # [kg]: split 10 kW least
    assert _nearest_tie(c, total, 1, 4, 0.005) == 4  # every split power ties: the one it ran at
    assert _nearest_tie(c, total, 1, 3, 0.005) == 3
    assert _nearest_tie(c, total, 1, 3, 0.0005) == 4  # 30 kW is beyond the band: the nearest tie, 40 kW
    assert _nearest_tie(c, total, 1, 3, 0.00005) == 1  # nothing ties: the least
    assert _nearest_tie(c, total, 1, 0, 0.005) == 1  # from EV (5 kg is far beyond): the lowest tying power
    assert _nearest_tie(c, total, 1, 7, 0.005) == 8  # parallel before: the parallel tie
    assert _nearest_tie(c, total, 1, 6, 0.0001) == 1  # parallel before, no parallel tie: the least


def test_the_smoothed_replays_only_add_to_the_plain_ones():
    """The DP's smoothing phase (DPConfig.smoothing_g) replays the best plain policy with near-ties
    broken towards the power of the step before: its plain iterations are the same to the bit,
    and the answer is the best confirmed replay of all (never worse than without the phase); the
    controller drives the chosen policy, smoothing and all, as its replay did."""
    import dataclasses

    vehicle, cycle = hev_env.load_vehicle(), hev_env.load_cycle("udds")
    plain = solve(vehicle, cycle, grid=dataclasses.replace(COARSE, smoothing_iterations=0), engine_temp_c=90.0)
    smooth = solve(vehicle, cycle, grid=dataclasses.replace(COARSE, smoothing_iterations=2), engine_temp_c=90.0)
    n = len(plain.iterations)

    def outcome(it):
        return it.planned_fuel_kg, it.planned_soc_final, it.replay_fuel_kg, it.replay_soc_final

    assert [outcome(it) for it in smooth.iterations[:n]] == [outcome(it) for it in plain.iterations]
    assert [it.smoothing_kg for it in smooth.iterations[n:]] == [1e-5, 1e-5]
    assert all(it.smoothing_kg == 0.0 for it in plain.iterations)

    from hev_agents.dp import _score

    assert _score(smooth, smooth.chosen, 0.6) <= _score(plain, plain.chosen, 0.6)  # (confirmed first, then fuel)
    assert [it.solved for it in smooth.iterations[n:]] == [False, True]  # the first round re-drives the solved policy
    assert smooth.smoothing_kg == smooth.chosen.smoothing_kg > 0.0  # here a smoothed replay is the best
    controller = DynamicProgramming(dataclasses.replace(COARSE, smoothing_iterations=2))
    run = hev_env.simulate(vehicle, cycle, controller, engine_temp_c=90.0)
    assert run.metrics["fuel_kg"] == pytest.approx(smooth.chosen.replay_fuel_kg, rel=1e-12)
    assert run.metrics["soc_final"] == pytest.approx(smooth.chosen.replay_soc_final, abs=1e-12)


def test_dp_iterations_correct_the_quasi_static_model():
    """Without the replays' corrections, the quasi-static plan misjudges the plant by more than
    the iterated one does (the start's energy, the transients, the battery's RC branch)."""
    vehicle, cycle = hev_env.load_vehicle(), hev_env.load_cycle(SHORT)
    raw = solve(vehicle, cycle, iterate=False)
    session = DriveSession(vehicle, cycle, control_dt_s=1.0, soc_initial=0.6, engine_temp_c=25.0)
    played = replay(raw, session)
    iterated = solve(vehicle, cycle).chosen
    raw_gap = abs(played.total_fuel_kg - raw.plan.total_fuel_kg) / played.total_fuel_kg
    assert abs(iterated.fuel_gap) < raw_gap


def test_dp_stage_battery_arithmetic():
    """A stage's SOC change from a grid point is the quasi-static model's coulomb count of the
    battery's current (QuasiStaticModel.soc_rate: the closed-form root at the OCV and resistance,
    the coulombic share stored when charging); its fuel is the model's plus the class's prior."""
    sol = solve(hev_env.load_vehicle(), hev_env.load_cycle(SHORT), grid=COARSE, iterate=False, engine_temp_c=90.0)
    st = sol.stages
    dummy = np.zeros((st.soc_grid.size, 3))
    k = int(np.argmax(st.accel))  # a launch: discharging in EV, charging with much engine power
    fuel, nxt, _, ok = st.stage(k, 0.6, dummy)
    rate, _ = st.model.soc_rate(0.6, st.battery_power_w[k])
    for u in np.flatnonzero(ok):
        assert nxt[0, u] == pytest.approx(0.6 + rate[u] * 1.0, abs=1e-12)
        start = st.state_after[u]  # from the engine off: EV, or a start with its prior cost
        assert fuel[0, u] == pytest.approx(st.fuel_kg[k, u] + st.fuel_corr_kg[k, start], abs=1e-15)
    assert (st.battery_power_w[k, ok] > 0).any() and (st.battery_power_w[k, ok] < 0).any()
    assert st.fuel_corr_kg[k, 1] == pytest.approx(COARSE.start_cost_g * 1e-3)


def test_dp_stages_price_the_battery_at_its_replayed_temperature():
    """A warmer pack: its OCV lower by the temperature coefficient, its resistances lower by the
    Arrhenius factor, its limits derated above 45 C (from the vehicle's parameters); a stage's
    SOC change is the closed-form current there; a replay's battery temperatures are what the
    stages learn and price the next solve at."""
    vehicle = hev_env.load_vehicle()
    bat = vehicle.battery
    m = QuasiStaticModel(vehicle)
    offset, f_r, f_lim = m.battery_temperature_terms([25.0, 35.0, 50.0])
    ref_k = bat.reference_temp_c + 273.15
    assert bat.reference_temp_c == 25.0 and bat.ocv_temp_coeff_v_per_k < 0
    assert offset == pytest.approx([0.0, 10.0 * bat.ocv_temp_coeff_v_per_k, 25.0 * bat.ocv_temp_coeff_v_per_k])
    assert f_r == pytest.approx([1.0, *np.exp(bat.resistance_activation_k * (1.0 / (np.array([35.0, 50.0]) + 273.15)
                                                                         - 1.0 / ref_k))])
    assert f_lim == pytest.approx([1.0, 1.0, 0.75])  # (the derating: 1 at 45 C, 0.5 at 55 C)

    sol = solve(vehicle, hev_env.load_cycle(SHORT), grid=COARSE, iterate=False, engine_temp_c=90.0)
    st = sol.stages.copy()
    st._battery_at(np.full(st.n, 40.0))
    k = int(np.argmax(st.accel))
    _, nxt, _, ok = st.stage(k, 0.6, np.zeros((st.soc_grid.size, 3)))
    (off40,), (f40,), _ = m.battery_temperature_terms([40.0])
    ocv0, r_dis, r_chg = (float(x) for x in m.battery_tables(0.6))
    ocv = ocv0 + off40
    assert (st.battery_power_w[k, ok] > 0).any() and (st.battery_power_w[k, ok] < 0).any()  # both ways checked
    for u in np.flatnonzero(ok):
        p = st.battery_power_w[k, u]
        r = (r_dis if p > 0 else r_chg) * f40
        current = (ocv - np.sqrt(ocv * ocv - 4.0 * r * p)) / (2.0 * r)
        stored = current if current >= 0 else m.coulombic_efficiency * current
        assert nxt[0, u] == pytest.approx(0.6 - stored / (3600.0 * m.capacity_ah), abs=1e-12)

    assert (sol.stages.battery_temp_c == 25.0).all()  # before any replay: the ambient, where the pack starts
    log = replay(sol, DriveSession(vehicle, hev_env.load_cycle(SHORT), control_dt_s=1.0, soc_initial=0.6,
                                   engine_temp_c=90.0))
    assert log.battery_temp_c[-1] > log.battery_temp_c[0] + 0.05  # the pack warms over the cycle
    learnt = sol.stages.copy()
    learnt.learn(log)
    assert learnt.battery_temp_c == pytest.approx(log.battery_temp_c)
    assert learnt.tables().resistance_factor == pytest.approx(m.battery_temperature_terms(log.battery_temp_c)[1])


def test_dp_refuses_a_cycle_the_vehicle_cannot_follow():
    with pytest.raises(ConfigError, match=r"'wot_0_60_0' cannot be followed at t = 1-2 s: it asks \d+ kW"):
        solve(hev_env.load_vehicle(), hev_env.load_cycle("wot_0_60_0"))


def test_dp_replay_beats_the_rule_on_the_udds():
    rule = hev_env.simulate("escape_hybrid_2005", "udds", "rule", **WARM).metrics
    dp = hev_env.simulate("escape_hybrid_2005", "udds", DynamicProgramming(COARSE), **WARM).metrics
    assert abs(dp["soc_final"] - dp["soc_initial"]) <= 0.005
    assert dp["soc_corrected_l_per_100km"] < rule["soc_corrected_l_per_100km"]


def test_a_cold_engine_is_held_on_and_every_controller_uses_it():
    """From a cold start the low-level control holds the engine on (override engine_warm_up) until
    the warm-up threshold, whatever the controller asks; the rule, ECMS and the DP see it
    (SupervisoryInput.warm_up) and choose the engine's power themselves meanwhile."""
    for controller in ("rule", "ecms", DynamicProgramming(COARSE)):
        r = hev_env.simulate("escape_hybrid_2005", "udds", controller)
        m, t = r.metrics, r.trace
        warm_until = t.time_s[t.engine_temp_c >= 50.0].min()
        assert 60.0 < warm_until < 600.0
        assert (t.engine_speed_rpm[t.time_s < warm_until - 5.0] > 0).mean() > 0.95  # on while cold
        assert m["override_fractions"]["engine_warm_up"] > 0
        assert (t.engine_power_request_kw[t.time_s < warm_until - 5.0] > 0).mean() > 0.5  # asked by the controller


def test_benchmark_json(capsys):
    assert main(["benchmark", "--controllers", "rule", "--cycles", SHORT, "--json", "--quiet"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert len(rows) == 1
    assert set(rows[0]) == set(ROW_KEYS)
    r = rows[0]
    assert 0 <= r["wheel_torque_error_rms_frac"] < 0.05 and r["battery_limit_excess_max_frac"] < 0.01
    assert 50 < r["pct_of_dp"] <= 100 + DP_TOLERANCE_PCT and r["runs"] == 1 and r["soc_initial"] == 0.6


def test_charge_sustaining_is_sae_j1711s_one_percent_of_the_fuel_energy():
    vehicle, cycle = hev_env.load_vehicle(), hev_env.load_cycle(SHORT)
    m = dict(hev_env.simulate(vehicle, cycle, "rule", **WARM).metrics)
    fuel_kj = m["fuel_kg"] * vehicle.engine.fuel_lhv_mj_per_kg * 1e3
    for share, sustaining in ((0.009, True), (-0.009, True), (0.011, False), (-0.011, False)):
        m["battery_energy_used_kj"] = share * fuel_kj
        row = _row(vehicle, cycle, "rule", m, m["fuel_kg"])
        assert row["charge_sustaining"] is sustaining and row["battery_energy_share"] == pytest.approx(share, rel=1e-9)


def test_pooled_runs_give_the_mean_and_the_spread():
    rows = [{"controller": "ppo:a", "cycle": "c", "vehicle": "v", "soc_initial": 0.6, "soc_corrected_mpg": mpg,
             "pct_of_dp": pct, "engine_starts": starts, "charge_sustaining": cs}
            for mpg, pct, starts, cs in ((40.0, 95.0, 10, True), (44.0, 99.0, 13, False))]
    row = _aggregate("ppo:runs/*", rows)
    assert row["controller"] == "ppo:runs/*" and row["runs"] == 2
    assert row["soc_corrected_mpg"] == 42.0 and (row["soc_corrected_mpg_min"], row["soc_corrected_mpg_max"]) == (40.0, 44.0)
    assert row["pct_of_dp"] == 97.0 and (row["pct_of_dp_min"], row["pct_of_dp_max"]) == (95.0, 99.0)
    assert row["engine_starts"] == 11.5 and row["charge_sustaining"] is False


def test_the_benchmark_runs_the_longest_cycles_first_and_gives_the_rows_in_the_order_asked(monkeypatch):
    """A job's DP solves grow with its cycle's length: the longest go to the workers first, so a
    worker's last job is a short one; the rows stay in the order of the cycles and SOCs asked."""
    import hev_agents.benchmark as benchmark

    ran = []

    def job(args):
        _, cycle, soc, _, _ = args
        ran.append((cycle, soc))
        return [{"cycle": cycle, "soc_initial": soc}]

    monkeypatch.setattr(benchmark, "_job", job)
    cycles = ["stop_and_go", "hwfet", "ftp75", "udds"]  # 153, 765, 1874 and 1369 s long
    rows = run_benchmark(["rule"], cycles, soc_initials=(0.5, 0.7), workers=1)
    assert [c for c, _ in ran] == ["ftp75", "ftp75", "udds", "udds", "hwfet", "hwfet", "stop_and_go", "stop_and_go"]
    assert [(r["cycle"], r["soc_initial"]) for r in rows] == [(c, s) for c in cycles for s in (0.5, 0.7)]
    # a Cycle object as well as names, a cycle asked twice, the SOCs from a generator
    nedc = hev_env.load_cycle("nedc")
    ran.clear()
    rows = run_benchmark(["rule"], ["stop_and_go", nedc, "stop_and_go"], soc_initials=(s for s in [0.6]), workers=1)
    assert [c for c, _ in ran] == [nedc, "stop_and_go", "stop_and_go"]
    assert [r["cycle"] for r in rows] == ["stop_and_go", nedc, "stop_and_go"]


def test_no_controller_beats_the_dp_on_short_cycles():
    """The yardstick's second promise, on the stop-and-go test from a cold engine and from two
    other initial SOCs: rule, ECMS and the shipped PPO score at most 100.3 % of the DP to the same
    final SOC; and on the Prius, whose ECMS and PPO charge through the warm-up (101.0 % and
    100.9 % before the engine's temperature joined the DP's state)."""
    rows = run_benchmark(["rule", "ecms", "ppo"], [SHORT], soc_initials=(0.5, 0.7), workers=1)
    rows += run_benchmark(["rule", "ecms", "ppo"], [SHORT], "prius_2010", workers=1)
    assert len(rows) == 9
    for r in rows:
        assert r["pct_of_dp"] is not None and 80.0 < r["pct_of_dp"] <= 100 + DP_TOLERANCE_PCT, r


def test_a_run_ending_far_from_its_initial_soc_is_scored_against_a_second_solve_from_scratch():
    """ECMS at a constant factor of 3 (no SOC feedback) charges the Prius's battery by 0.12 over
    the stop-and-go test. The charge-sustaining solve's corrections, measured on another path,
    priced the DP to that SOC at 102 % of the run (scripts/dp_report.py --parts far); the
    benchmark's second solve, from no corrections, brings it within the DP's tolerance, and the
    benchmark takes the better of the two."""
    import dataclasses

    from hev_agents.benchmark import FAR_FROM_INITIAL_SOC, dp_fuel_to, dp_solutions

    vehicle, cycle = hev_env.load_vehicle("prius_2010"), hev_env.load_cycle(SHORT)
    dp = DynamicProgramming()
    hev_env.simulate(vehicle, cycle, dp, soc_initial=0.6, **WARM)
    config = dataclasses.replace(load_ecms_config(vehicle="prius_2010"), equivalence_factor=3.0, soc_gain=0.0,
                                 soc_integral_gain=0.0)
    m = hev_env.simulate(vehicle, cycle, ECMS(config), soc_initial=0.6, **WARM).metrics
    assert m["soc_final"] - 0.6 > FAR_FROM_INITIAL_SOC
    solutions = dp_solutions(vehicle, cycle, dp.solution, m["soc_final"])
    assert len(solutions) == 2 and solutions[1].run == dp.solution.run  # the same step and temperatures
    first, scored = (100.0 * dp_fuel_to(sols, m["soc_final"]) / m["fuel_kg"] for sols in (solutions[:1], solutions))
    assert first > 100.0 + DP_TOLERANCE_PCT  # what the second solve is for (101.98 % when written)
    assert 90.0 < scored <= 100.0 + DP_TOLERANCE_PCT


def test_benchmark_flags_what_a_reader_must_know():
    row = {"charge_sustaining": False, "pct_of_dp": 100.5}
    assert flags(row) == "not charge-sustaining; ABOVE THE DP"
    assert flags({"charge_sustaining": True, "pct_of_dp": None}) == "no DP for its final SOC"
    assert flags({"charge_sustaining": True, "pct_of_dp": 99.0}) == ""
    assert flags({"charge_sustaining": True, "pct_of_dp": 99.0, "drivability_vs_ecms": "engine_starts 40 (ECMS 20)"}) \
        == "drivability worse than ECMS: engine_starts 40 (ECMS 20)"


def test_drivability_is_flagged_against_ecms_beyond_its_margins():
    from hev_agents.benchmark import WORSE_THAN_ECMS, drivability_vs

    ecms = {"engine_starts": 20, "start_torque_dip_max_frac": 0.10, "wheel_torque_error_rms_frac": 0.01,
            "jerk_rms_mps3": 0.20}
    assert drivability_vs(dict(ecms), ecms) == ""
    factor, offset = WORSE_THAN_ECMS["engine_starts"]
    assert drivability_vs({**ecms, "engine_starts": factor * 20 + offset}, ecms) == ""  # at the margin: not flagged
    assert drivability_vs({**ecms, "engine_starts": 33}, ecms) == "engine_starts 33 (ECMS 20)"
    worse = drivability_vs({**ecms, "start_torque_dip_max_frac": 0.2, "jerk_rms_mps3": 0.3}, ecms)
    assert worse == "start_torque_dip_max_frac 20.0% (ECMS 10.0%), jerk_rms_mps3 0.30 (ECMS 0.20)"


def test_benchmark_runs_from_several_socs_and_pools_runs(tmp_path, capsys):
    """--soc-initial gives a row per SOC; ALGO:PATTERN pools the matching run folders into one
    row with the mean and the spread; every file written is announced on stderr."""
    shipped = Path(hev_agents.__file__).parent / SHIPPED_POLICY
    for seed in (1, 2):
        shutil.copytree(shipped, tmp_path / f"seed{seed}")
    out = tmp_path / "out"
    spec = f"ppo:{tmp_path}/seed*"
    assert main(["benchmark", "--controllers", f"rule,{spec}", "--cycles", SHORT, "--soc-initial", "0.55,0.65",
                 "--out", str(out), "--workers", "2"]) == 0
    err = capsys.readouterr().err
    for name in ("benchmark.csv", "benchmark.json", "benchmark.png"):
        assert f"wrote {out / name}" in err and (out / name).stat().st_size > 0
    rows = json.loads((out / "benchmark.json").read_text())["rows"]
    assert sorted((r["controller"], r["soc_initial"]) for r in rows) == [
        (spec, 0.55), (spec, 0.65), ("rule", 0.55), ("rule", 0.65)]
    pooled = next(r for r in rows if r["controller"] == spec)
    # two copies of one policy: their spread is nil and their mean is either run's figure
    assert pooled["runs"] == 2 and pooled["pct_of_dp_min"] == pooled["pct_of_dp"] == pooled["pct_of_dp_max"]
    assert 80 < pooled["pct_of_dp"] <= 100 + DP_TOLERANCE_PCT


@pytest.mark.parametrize("args, message", [
    (["--soc-initial", "0.5,high"], "--soc-initial 0.5,high: 'high' is not a number"),
    (["--soc-initial", "0.3"], "0.3 is outside 0.45-0.75 (the DP's SOC grid"),
    (["--workers", "0"], "--workers 0: expected a whole number >= 1"),
    (["--controllers", "rule,ppo:/no/such/runs*"], "no run folder matches '/no/such/runs*'"),
])
def test_benchmark_bad_input_is_one_line_and_status_2(capsys, args, message):
    assert main(["benchmark", "--controllers", "rule", "--cycles", SHORT, *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_benchmark_unknown_controller_is_status_2(capsys):
    assert main(["benchmark", "--controllers", "rule,ecsm", "--cycles", SHORT]) == 2
    assert "did you mean 'ecms'" in capsys.readouterr().err


def test_ecms_does_not_chatter_at_rest_when_the_battery_is_low():
    """At a low SOC charging at standstill can be the cheapest choice: a running engine is not
    stopped just because the car stands (it was: 9 starts from SOC 0.42, against 6 now)."""
    low = hev_env.simulate("escape_hybrid_2005", SHORT, "ecms", soc_initial=0.42).metrics
    assert low["engine_starts"] <= 7
    assert low["soc_final"] > 0.42


def test_the_default_benchmark_needs_neither_torch_nor_stable_baselines3():
    """The shipped policy is data run in numpy: `hev benchmark` with its default controllers (ppo
    among them) works where the rl extra is not installed."""
    code = ("import sys; sys.modules['torch'] = None; sys.modules['stable_baselines3'] = None\n"
            "from hev_agents.cli import main\n"
            "sys.exit(main(['benchmark', '--cycles', 'stop_and_go', '--json', '--quiet']))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = json.loads(done.stdout)["rows"]
    assert [r["controller"] for r in rows] == ["rule", "ecms", "dp", "ppo"]


def test_the_bar_chart_wraps_many_cycles_onto_panels_a_reader_can_read(tmp_path):
    """16 cycles from two SOCs: panels of at most CYCLES_PER_PANEL cycles (three per SOC), so
    the figure is no wider than six cycles' worth and one panel tall per part."""
    from PIL import Image

    from hev_agents.benchmark import CYCLES_PER_PANEL, bar_chart

    rows = [{"cycle": f"c{j}", "controller": c, "soc_initial": soc, "vehicle": "v", "pct_of_dp": 95.0 + i,
             "soc_corrected_mpg": 40.0, "charge_sustaining": True}
            for soc in (0.5, 0.7) for j in range(16) for i, c in enumerate(("rule", "ecms", "dp"))]
    bar_chart(rows, tmp_path / "wide.png")
    bar_chart([r for r in rows if r["cycle"] in ("c0", "c1")], tmp_path / "narrow.png")
    wide, narrow = Image.open(tmp_path / "wide.png").size, Image.open(tmp_path / "narrow.png").size
    assert CYCLES_PER_PANEL == 6
    assert wide == (1440, 2 * 3 * 450)  # (dpi 100: 1.6 in x 6 cycles x 3 controllers / 2 wide, 2 SOCs x 3 parts tall)
    assert narrow == (800, 2 * 450)
