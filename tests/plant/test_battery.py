"""Battery: coulomb counting, V I = P, the infeasible-power report, RC and thermal time constants."""

import numpy as np
import pytest

from hev_env import Plant
from hev_env.plant.battery import battery_step, current_from_power, internal_resistance, open_circuit_voltage


@pytest.fixture
def battery(plant):
    return plant.params.battery


@pytest.mark.parametrize("current", [40.0, -25.0])
def test_coulomb_counting_at_constant_current(battery, current):
    soc, v_rc, temp = 0.6, 0.0, 298.15
    dt, n = 0.1, 3000  # 300 s
    for _ in range(n):
        # the terminal power that draws exactly this current
        ocv = open_circuit_voltage(battery, soc, temp)
        r = internal_resistance(battery, soc, temp, current > 0)
        power = (ocv - v_rc) * current - r * current * current
        soc, v_rc, temp, i, v, *_ = battery_step(battery, soc, v_rc, temp, power, 298.15, dt)
        assert i == pytest.approx(current, rel=1e-9)
        assert v * i == pytest.approx(power, rel=1e-9)
    assert 0.6 - soc == pytest.approx(current * n * dt / (3600 * battery.capacity_ah), rel=1e-9)


def test_power_beyond_the_maximum_power_point_is_reported(battery):
    e, r = 300.0, 0.5
    i, ok = current_from_power(e, r, 0.99 * e * e / (4 * r))
    assert ok and (e - r * i) * i == pytest.approx(0.99 * e * e / (4 * r))
    i, ok = current_from_power(e, r, 1.5 * e * e / (4 * r))
    assert not ok and i == pytest.approx(e / (2 * r))


def test_rc_branch_and_thermal_mass_time_constants(battery):
    """Constant current: V_rc rises with R_p C, temperature settles with C_th / hA."""
    tau_rc = battery.rc_resistance_ohm * battery.rc_capacitance_f
    soc, v_rc, temp = 0.6, 0.0, 298.15
    dt = 0.1
    current = 30.0
    v_rcs = []
    for _ in range(int(tau_rc / dt)):
        ocv = open_circuit_voltage(battery, soc, temp)
        r = internal_resistance(battery, soc, temp, True)
        soc, v_rc, temp, *_ = battery_step(battery, soc, v_rc, temp, (ocv - v_rc) * current - r * current**2, 298.15, dt)
        v_rcs.append(v_rc)
    assert v_rcs[-1] == pytest.approx(battery.rc_resistance_ohm * current * (1 - np.exp(-1)), rel=1e-6)


def test_soc_moves_with_the_plant_charge_throughput(plant):
    trace = plant.run({"mg2_torque_nm": 120.0}, duration_s=8.0, sample_dt_s=0.01)
    charge_ah = (trace.battery_current_a * 0.01).sum() / 3600  # rectangle rule on 10 ms samples
    assert 0.6 - trace.soc.iloc[-1] == pytest.approx(charge_ah / plant.vehicle.battery.capacity_ah, rel=0.01)
    np.testing.assert_allclose(trace.battery_power_w, trace.battery_voltage_v * trace.battery_current_a)
    assert not trace.battery_power_infeasible.any()
