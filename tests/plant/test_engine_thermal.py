"""The engine's lumped thermal mass (docs/model.md §2.4) against its analytic solutions, and the
cold engine's friction and fuel."""

import numpy as np
import pytest

import hev_env
from hev_env import Plant
from hev_env.plant.engine import ENGINE_ON, cold_factor, engine_step, friction_torque, fuel_rate
from hev_env.plant.engine_thermal import engine_temperature_step, heat_loss_w, soak_temperature
from hev_env.plant.layout import STATE_SIZE, S
from hev_env.units import KELVIN


@pytest.fixture
def thermal(plant):
    return plant.params.engine.thermal


def test_a_closed_thermostat_engine_heats_at_the_heat_share_of_its_waste_heat(thermal):
    """Below the thermostat, C dT/dt = s (P_fuel - P_brake) - G_amb (T - T_amb): from ambient the
    initial rate is s (P_fuel - P_brake) / C."""
    fuel_w, brake_w, t0 = 40e3, 12e3, 25.0 + KELVIN
    t1 = engine_temperature_step(thermal, t0, fuel_w, brake_w, t0, 1.0)
    assert t1 - t0 == pytest.approx(thermal.heat_share * (fuel_w - brake_w) / thermal.heat_capacity_j_per_k, rel=1e-12)


def test_held_heat_settles_on_the_first_order_solution_below_the_thermostat(thermal):
    """Constant heat Q, thermostat shut: T(t) = T_amb + Q/G (1 - exp(-t G / C)); here Q small enough
    that the equilibrium stays below the opening."""
    g, c = thermal.ambient_conductance_w_per_k, thermal.heat_capacity_j_per_k
    ambient = 20.0 + KELVIN
    q = 0.5 * g * (thermal.thermostat_open_k - ambient)  # the equilibrium half-way to the opening
    temp, dt, t_end = ambient, 1.0, c / g  # one time constant
    for _ in range(int(t_end / dt)):
        temp = engine_temperature_step(thermal, temp, q / thermal.heat_share, 0.0, ambient, dt)
    assert temp - ambient == pytest.approx(q / g * (1.0 - np.exp(-1.0)), rel=2e-3)


def test_the_thermostat_holds_the_engine_near_its_opening(thermal):
    """At 20 kW of heat the equilibrium sits where the radiator's share of the opening carries it."""
    ambient, temp = 25.0 + KELVIN, 60.0 + KELVIN
    for _ in range(20000):
        temp = engine_temperature_step(thermal, temp, 20e3 / thermal.heat_share, 0.0, ambient, 0.5)
    assert heat_loss_w(thermal, temp, ambient) == pytest.approx(20e3, rel=1e-3)
    assert thermal.thermostat_open_k < temp < thermal.thermostat_full_k


@pytest.mark.parametrize("start_c", [70.0, 92.0])  # below the thermostat's opening, and well open
def test_a_parked_engine_cools_with_the_engine_bay_time_constant(thermal, start_c):
    """A parked engine relaxes to ambient as exp(-t G_amb / C), hot or not: its coolant pump stops
    with it, so the radiator carries nothing even with the thermostat open."""
    ambient, start = 20.0 + KELVIN, start_c + KELVIN
    tau = thermal.heat_capacity_j_per_k / thermal.ambient_conductance_w_per_k
    for t in (600.0, 3600.0, 86400.0):
        after = soak_temperature(thermal, start, ambient, t)
        assert after - ambient == pytest.approx((start - ambient) * np.exp(-t / tau), rel=1e-12)


def test_a_cold_engine_has_more_friction_and_burns_the_warm_map_fuel_of_its_combustion_torque(plant):
    e, tables = plant.params.engine, plant.tables
    warm, cold = e.warm_temp_k, 22.0 + KELVIN
    assert cold_factor(e, warm) == 1.0 and cold_factor(e, warm + 10.0) == 1.0
    assert cold_factor(e, cold) == pytest.approx((cold / warm) ** -e.friction_temp_exponent)
    assert 1.7 < cold_factor(e, cold) < 2.4  # docs/vehicles.md §F1: friction about doubles at 22 C
    omega, command = 200.0, 60.0
    torques, fuels = [], []
    for temp in (warm, cold):
        x = np.zeros(STATE_SIZE)
        for _ in range(400):  # settle the torque lag
            t, fuel = engine_step(e, tables, x, S.eng_lag, ENGINE_ON, command, omega, temp)
        torques.append(t)
        fuels.append(fuel)
    assert torques[0] == pytest.approx(command) and torques[1] == pytest.approx(command)
    extra = (cold_factor(e, cold) - 1.0) * friction_torque(e, tables, omega)
    assert fuels[1] == pytest.approx(fuel_rate(e, tables, omega, command + extra), rel=1e-9)
    assert fuels[1] > fuels[0]


def test_runs_start_at_the_ambient_unless_told_or_warm_by_the_cycle():
    plant = Plant("prius_2010")
    plant.reset()
    assert plant.state[S.eng_temp] == pytest.approx(plant.params.engine.warm_temp_k)
    m = hev_env.simulate("prius_2010", "stop_and_go", "rule", ambient_temp_c=10.0).metrics
    assert m["engine_temp_initial_c"] == pytest.approx(10.0)
    assert hev_env.simulate("prius_2010", "hwfet", "rule").metrics["engine_temp_initial_c"] > 80.0  # warm start
    assert hev_env.simulate("prius_2010", "stop_and_go", "rule", engine_temp_c=70.0).metrics[
        "engine_temp_initial_c"] == pytest.approx(70.0)
    with pytest.raises(hev_env.ConfigError, match="engine_temp_c = 300"):
        hev_env.simulate("prius_2010", "stop_and_go", "rule", engine_temp_c=300)
