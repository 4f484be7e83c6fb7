"""The FTP-75 as the EPA runs it (docs/model.md §12.4): cold start, three bags, the soak, the
weighting; the cold start's cost against the published range for hybrids."""

import numpy as np
import pytest

import hev_env
from hev_env.control import accounting
from hev_env.cycles import load_cycle
from hev_env.simulation import DriveSession

VEHICLES = ("escape_hybrid_2005", "prius_2010")
_runs = {}


def run(vehicle, cycle="ftp75"):
    if (vehicle, cycle) not in _runs:
        _runs[vehicle, cycle] = hev_env.simulate(vehicle, cycle, "rule")
    return _runs[vehicle, cycle]


def test_the_schedule_bags_and_soak():
    c = load_cycle("ftp75")
    assert c.duration_s == pytest.approx(1874.0) and c.distance_km == pytest.approx(17.77, abs=0.01)
    assert [b[0] for b in c.bags] == ["bag1", "bag2", "bag3"] and c.bags[2][1] == pytest.approx(1369.0)
    assert c.soaks == ((1369.0, 600.0),) and not c.warm_start
    hot = load_cycle("ftp75_hot")
    assert hot.warm_start and hot.soaks == () and np.array_equal(hot.speed_mps, c.speed_mps)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_epa_weighting_of_the_bags(vehicle):
    """0.43 (bags 1 + 2) + 0.57 (bags 3 + 2), fuel per distance (40 CFR 86.144), from the bags."""
    r = run(vehicle)
    m, v = r.metrics, r.vehicle
    b = m["bags"]
    assert sum(x["distance_km"] for x in b.values()) == pytest.approx(m["distance_km"], rel=1e-9)
    assert sum(x["fuel_kg"] for x in b.values()) == pytest.approx(m["fuel_kg"], rel=1e-9)

    def per_km(bag):  # SOC-corrected fuel per km
        fuel = bag["fuel_kg"] + accounting.fuel_equivalent_kg(v, bag["battery_energy_used_kj"] * 1e3)
        return fuel, bag["distance_km"]

    (f1, d1), (f2, d2), (f3, d3) = (per_km(b[k]) for k in ("bag1", "bag2", "bag3"))
    weighted = 0.43 * (f1 + f2) / (d1 + d2) + 0.57 * (f3 + f2) / (d3 + d2)
    l100 = accounting.litres_per_100km(weighted, v.engine.fuel_density_kg_per_l, 1.0)
    assert m["epa_weighted_mpg"] == pytest.approx(accounting.mpg(l100), rel=1e-9)
    assert abs(m["energy_residual_fraction"]) < 1e-3  # the books close across the soak


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_a_cold_ftp_burns_more_than_a_hot_one_within_the_published_range(vehicle):
    """EPA's bag data for hybrids (docs/vehicles.md §F1): bag 1 burns 1.06-1.25 times bag 3's
    fuel per mile, and the composite of a hot-start FTP reads 1.6-6.6 % above the cold one."""
    cold = run(vehicle).metrics
    hot = run(vehicle, "ftp75_hot").metrics
    b = cold["bags"]
    ratio = b["bag3"]["soc_corrected_mpg"] / b["bag1"]["soc_corrected_mpg"]
    assert 1.06 <= ratio <= 1.25
    assert 1.016 <= hot["epa_weighted_mpg"] / cold["epa_weighted_mpg"] <= 1.066
    assert cold["engine_temp_initial_c"] == pytest.approx(25.0) and hot["engine_temp_initial_c"] > 80.0


def test_the_soak_is_a_time_jump_that_cools_the_engine_and_battery():
    """At the end of bag 2 the car parks 600 s: no control step passes, the engine (thermostat
    shut) cools as exp(-t G / C) and bag 3 starts from the cooled engine."""
    v, c = hev_env.load_vehicle("escape_hybrid_2005"), load_cycle("ftp75")
    s = DriveSession(v, c)
    ctrl = hev_env.make_controller("rule")
    ctrl.reset(v, c, 1.0)
    th = s.plant.params.engine.thermal
    while s.time_s < 1369.0 - 1e-9:
        cmd = ctrl.act(s.inputs())
        s.step(cmd.engine_power_w, cmd.gen_brake)
    after = s.plant.state
    assert s.k == 1369 and after[hev_env.plant.layout.S.time] == pytest.approx(1369.0)  # the clock skipped it
    t_before = s.rows[s.k - 1, hev_env.control.layout.R.engine_temp_k]  # at the end of bag 2, before parking
    ambient = s.ambient_k
    expected = ambient + (t_before - ambient) * np.exp(-600.0 * th.ambient_conductance_w_per_k / th.heat_capacity_j_per_k)
    assert after[hev_env.plant.layout.S.eng_temp] == pytest.approx(expected)
    assert t_before - expected > 2.0  # it cooled
    assert s.inputs().engine_temp_c == pytest.approx(expected - 273.15)


def test_the_prius_is_warm_within_the_first_mile_and_a_half_of_a_cold_ftp():
    """Gen 3 Prius owners' logs (2nd, docs/vehicles.md §F1): about 50 s of catalyst heating, then
    the engine is held on until its coolant reaches 40 C, within 1-1.5 miles."""
    r = run("prius_2010")
    t = r.trace
    released = t.engine_temp_c >= r.vehicle.control.warm_up_engine_on_below_c
    assert 0.5 < t.distance_m[released.idxmax()] / 1609.34 < 1.5


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_the_warm_up_ends_in_bag_1_and_the_thermostat_opens_in_bag_2(vehicle):
    t = run(vehicle).trace
    v = hev_env.load_vehicle(vehicle)
    released = t.engine_temp_c >= v.control.warm_up_engine_on_below_c
    assert t.time_s[released.idxmax()] < 505.0
    warm = t.engine_temp_c >= v.engine.thermal.thermostat_open_c - 2.0
    assert 505.0 < t.time_s[warm.idxmax()] < 1369.0
