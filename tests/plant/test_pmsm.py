"""The dq machine model (Eq. 2-8): electrical time constant and the steady-state power balance."""

import numpy as np
import pytest

from hev_env.plant.pmsm import I_D, I_Q, PmsmParams, pmsm_step, torque_from_currents

Q = PmsmParams(pole_pairs=4.0, stator_resistance_ohm=0.05, d_inductance_h=0.0005, q_inductance_h=0.001,
               pm_flux_linkage_wb=0.1, max_current_a=400.0, current_bandwidth_rad_s=0.0, substeps=20)
DT = 1e-3


def run(q, torque, omega, v_dc, n):
    x = np.zeros(7)
    rows = [pmsm_step(q, x, 0, torque, omega, v_dc, DT) for _ in range(n)]
    return x, np.array(rows)


def test_lookup_controller_reaches_torque_with_the_electrical_time_constant():
    """Steady-state voltages: L_q dI_q/dt = R_s (I_q_ref - I_q), so tau = L_q / R_s."""
    tau = Q.q_inductance_h / Q.stator_resistance_ohm  # 20 ms
    x, rows = run(Q, 100.0, 50.0, 650.0, 200)
    t = DT * (1 + np.arange(rows.shape[0]))
    end_torque = torque_from_currents(Q, x[I_D], x[I_Q])
    assert end_torque == pytest.approx(100.0, rel=1e-3)
    # the mean torque of a step lags the end-of-step torque by half a step
    t63 = np.interp(100.0 * (1 - np.exp(-1)), rows[:, 0], t - DT / 2)
    assert t63 == pytest.approx(tau, rel=0.02)


def test_pi_controller_gives_the_chosen_bandwidth():
    q = Q._replace(current_bandwidth_rad_s=500.0)
    _, rows = run(q, 100.0, 50.0, 650.0, 100)
    t = DT * (1 + np.arange(rows.shape[0]))
    t63 = np.interp(100.0 * (1 - np.exp(-1)), rows[:, 0], t - DT / 2)
    assert t63 == pytest.approx(1 / 500.0, rel=0.05)


@pytest.mark.parametrize("torque, omega", [(120.0, 200.0), (-80.0, 300.0), (50.0, -150.0)])
def test_steady_state_power_is_mechanical_plus_copper_loss(torque, omega):
    _, rows = run(Q, torque, omega, 650.0, 400)
    t_mean, p_elec, p_copper = rows[-1]
    assert t_mean == pytest.approx(torque, rel=1e-3)
    assert p_elec == pytest.approx(t_mean * omega + p_copper, rel=1e-4, abs=0.5)


def test_field_weakening_keeps_the_voltage_within_the_bus():
    """Above base speed the controller asks for negative I_d and the torque is still delivered."""
    omega = 900.0  # electrical 3600 rad/s: back-EMF 360 V against a 200 V bus
    x, rows = run(Q, 30.0, omega, 300.0, 400)
    assert x[I_D] < -10.0
    assert rows[-1, 0] == pytest.approx(30.0, rel=0.02)


def test_torque_has_the_commanded_sign_across_the_speed_range():
    """250 N m asked on a 290 V bus: delivered in full at low speed, then falling with speed as
    the voltage limits it - never reversed."""
    from hev_env import Plant

    q = Plant("escape_hybrid_2005", overrides={"mg2.model": "pmsm_dq"}).params.mg2.pmsm
    torques = []
    for rpm in (500, 1230, 1500, 2000, 3000, 5000, 8000):
        x = np.zeros(7)
        for _ in range(300):
            t, _, _ = pmsm_step(q, x, 0, 250.0, rpm * np.pi / 30, 290.0, 1e-3)
        torques.append(t)
    torques = np.array(torques)
    assert torques[0] == pytest.approx(250.0, rel=1e-3)
    assert (torques > 0).all()
    assert (np.diff(torques) <= 1e-3).all()  # non-increasing, up to the loop's rounding
