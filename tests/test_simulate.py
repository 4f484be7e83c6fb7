"""simulate() on the standard cycles: the rule-based VSC's evidence, measured.

The fuel-economy figures are EPA's unadjusted values (docs/vehicles.md §E3); the calibration is
in the README."""

import numpy as np
import pytest

import hev_env

from hev_env.control import SupervisoryCommand, SupervisoryController
from hev_env import simulate

# EPA's unadjusted city (the cold-start FTP-75, bag-weighted) and highway figures (docs/vehicles.md §E3)
EPA_UNADJUSTED_MPG = {("escape_hybrid_2005", "ftp75"): 39.6, ("escape_hybrid_2005", "hwfet"): 39.44,
                      ("prius_2010", "ftp75"): 71.95, ("prius_2010", "hwfet"): 69.64}
_cache = {}


def run(vehicle, cycle):
    if (vehicle, cycle) not in _cache:
        _cache[vehicle, cycle] = simulate(vehicle, cycle, "rule")
    return _cache[vehicle, cycle]


@pytest.mark.parametrize("vehicle, cycle", sorted(EPA_UNADJUSTED_MPG))
def test_standard_cycles(vehicle, cycle):
    m = run(vehicle, cycle).metrics
    assert m["speed_error_rms_mps"] < 0.3
    assert abs(m["soc_final"] - m["soc_initial"]) <= 0.02  # charge-sustaining
    assert abs(m["energy_residual_fraction"]) < 1e-3
    figure = m["epa_weighted_mpg"] if cycle == "ftp75" else m["soc_corrected_mpg"]
    assert figure == pytest.approx(EPA_UNADJUSTED_MPG[vehicle, cycle], rel=0.03)
    assert m["distance_km"] == pytest.approx(run(vehicle, cycle).cycle.distance_km, rel=0.01)


def test_trace_and_metrics_carry_the_documented_columns():
    r = run("escape_hybrid_2005", "hwfet")
    for col in ["time_s", "target_speed_mps", "speed_mps", "accel_pedal", "brake_pedal", "wheel_torque_nm",
                "engine_speed_rpm", "engine_torque_nm", "generator_speed_rpm", "generator_torque_nm", "motor_speed_rpm",
                "motor_torque_nm", "battery_power_kw", "battery_voltage_v", "battery_current_a", "soc", "battery_temp_c",
                "fuel_rate_gps", "mode", "gen_brake_engaged"]:
        assert col in r.trace.columns
    assert len(r.trace) == 765
    assert set(r.metrics["mode_fractions"]) == {"ev", "positive_split", "negative_split", "parallel", "regen"}
    assert sum(r.metrics["mode_fractions"].values()) == pytest.approx(1.0)
    assert r.trace.soc.between(0, 1).all()
    # fuel in the metrics is the trace's fuel, and mpg is 235.215 / (L/100 km)
    assert r.trace.fuel_g_step.sum() / 1000 == pytest.approx(r.metrics["fuel_kg"], rel=1e-6)
    assert r.metrics["mpg"] == pytest.approx(235.215 / r.metrics["fuel_l_per_100km"], rel=1e-4)


def test_wot_0_60_0_shows_every_mode_and_a_plausible_0_60_time():
    m = simulate("escape_hybrid_2005", "wot_0_60_0", "rule", control_dt_s=0.1).metrics
    for mode in ("ev", "positive_split", "negative_split", "parallel"):
        assert m["mode_fractions"][mode] >= 0.01, mode
    # public figure 10.8 s for the heavier AWD model; see the README for why this model is slower
    assert 9.0 <= m["time_0_60_s"] <= 16.0


def test_soc_correction_moves_toward_the_raw_figure_when_charge_is_sustained():
    """A run that ends with more charge than it started gets a correction that raises its mpg."""
    m = simulate("escape_hybrid_2005", "stop_and_go", "rule", soc_initial=0.5).metrics
    assert m["soc_final"] > m["soc_initial"]
    assert m["soc_corrected_mpg"] > m["mpg"]


class Constant(SupervisoryController):
    def __init__(self, power, gen_brake=False):
        self.power, self.gen_brake = power, gen_brake

    def act(self, inputs):
        return SupervisoryCommand(self.power, self.gen_brake)


def test_engine_off_command_drives_electrically_until_the_soc_floor():
    """EV only: the low-level protection starts the engine when the SOC reaches its floor and
    reports it."""
    r = simulate("escape_hybrid_2005", "udds", Constant(0.0), soc_initial=0.45, engine_temp_c=90.0)
    assert r.metrics["override_fractions"]["engine_forced_on"] > 0
    assert r.trace.soc.min() > 0.30


def test_refused_generator_brake_is_reported():
    """A generator-brake request in EV (engine off) cannot be served: refused and reported."""
    r = simulate("escape_hybrid_2005", "stop_and_go", Constant(0.0, gen_brake=True), engine_temp_c=90.0)  # no warm-up
    assert r.metrics["override_fractions"]["gen_brake_refused"] > 0
    assert not r.trace.gen_brake_engaged.any()


def test_a_non_finite_request_is_a_clear_error():
    with pytest.raises(ValueError, match="engine_power_w = nan"):
        simulate("escape_hybrid_2005", "stop_and_go", Constant(float("nan")))


def test_the_trace_can_be_sampled_at_any_multiple_of_the_plant_step():
    coarse = simulate("escape_hybrid_2005", "stop_and_go", "rule")
    fine = simulate("escape_hybrid_2005", "stop_and_go", "rule", sample_dt_s=0.01)
    assert len(fine.trace) == 100 * len(coarse.trace)
    np.testing.assert_allclose(fine.trace.time_s.iloc[99::100].to_numpy(), coarse.trace.time_s.to_numpy())
    np.testing.assert_array_equal(fine.trace.speed_mps.iloc[99::100].to_numpy(), coarse.trace.speed_mps.to_numpy())
    assert fine.trace.fuel_g_step.sum() == pytest.approx(coarse.trace.fuel_g_step.sum(), rel=1e-12)
    assert fine.metrics["fuel_kg"] == coarse.metrics["fuel_kg"]  # the same run, only recorded more often
    with pytest.raises(hev_env.ConfigError, match="sample_dt_s = 0.3 is not allowed: it must divide"):
        simulate("escape_hybrid_2005", "stop_and_go", "rule", sample_dt_s=0.3)
