"""ECMS's adaptive equivalence factor (hev_env.control.equivalence_law) against its formula."""

import dataclasses
import math

import pytest

import hev_env
from hev_env.control.equivalence_law import AdaptiveEquivalence, shipped_law


def _law(dt_s: float = 1.0, **terms) -> AdaptiveEquivalence:
    # no regeneration reserve: the target is soc_target at every speed; no release unless asked
    law = dataclasses.replace(shipped_law("escape_hybrid_2005"), **{"regen_reserve": 0.0, "warm_up_release_s": 0.0, **terms})
    return AdaptiveEquivalence(hev_env.load_vehicle(), law, dt_s)


def test_the_factor_is_s0_plus_the_proportional_and_integral_terms():
    a = _law(warm_up_feedback=1.0)
    c = a.law
    s1 = a(10.0, 0.55)  # error 0.05: the integral takes one step of it first
    assert s1 == pytest.approx(c.equivalence_factor + c.soc_gain * 0.05 + c.soc_integral_gain * 0.05)
    s2 = a(10.0, 0.65)  # error -0.05: the integral is back to zero
    assert s2 == pytest.approx(c.equivalence_factor - c.soc_gain * 0.05)


@pytest.mark.parametrize("share", [0.0, 0.5, 1.0])
def test_while_a_cold_engine_is_held_on_only_the_warm_up_share_of_the_feedback_acts(share):
    a = _law(warm_up_feedback=share)
    c = a.law
    for _ in range(20):  # an integral built up while warm: 20 s at error 0.05
        a(10.0, 0.55)
    integral = 20 * c.soc_integral_gain * 0.05
    low, high = a.peek(10.0, 0.50, warm_up=True), a.peek(10.0, 0.70, warm_up=True)
    # the proportional term, scaled by the share (the integral moves by the share too, one step)
    assert low - high == pytest.approx(share * (c.soc_gain + c.soc_integral_gain) * 0.2)
    assert a(10.0, 0.70, warm_up=True) == pytest.approx(
        c.equivalence_factor + integral + share * (c.soc_gain + c.soc_integral_gain) * (0.6 - 0.7))
    if share == 0.0:  # the shipped laws: s = s0 + integral, the integral held, whatever the SOC
        assert a(10.0, 0.30, warm_up=True) == pytest.approx(c.equivalence_factor + integral)
        assert a(10.0, 0.60) == pytest.approx(c.equivalence_factor + integral)  # warm again, on target


def test_the_shipped_laws_hold_the_factor_through_the_warm_up_and_a_recorded_law_may_omit_the_terms():
    from hev_env.control.equivalence_law import SHIPPED_LAWS, EquivalenceLaw

    assert all(law.warm_up_feedback == 0.0 for law in SHIPPED_LAWS.values())
    six = {k: v for k, v in dataclasses.asdict(SHIPPED_LAWS["escape_hybrid_2005"]).items() if not k.startswith("warm_up")}
    law = EquivalenceLaw.from_mapping(six)
    assert (law.warm_up_feedback, law.warm_up_release_s) == (1.0, 0.0)  # the law before the terms existed


def test_the_surplus_a_warm_up_stored_is_released_with_its_time_constant():
    tau = 100.0
    a = _law(warm_up_feedback=0.0, warm_up_release_s=tau, soc_integral_gain=0.0)
    c = a.law
    for _ in range(5):
        a(5.0, 0.70, warm_up=True)  # warming up: the factor holds at s0 whatever the SOC
    assert a.peek(5.0, 0.70, warm_up=True) == c.equivalence_factor
    # the engine is warm at SOC 0.7, 0.1 above the target: the target starts at 0.7 ...
    assert a(5.0, 0.70) == pytest.approx(c.equivalence_factor)
    # ... and falls back to 0.6 as exp(-t / tau): after n more steps the surplus is 0.1 exp(-n / tau)
    for _ in range(300):
        s = a(5.0, 0.70)
    assert s == pytest.approx(c.equivalence_factor - c.soc_gain * 0.1 * (1.0 - math.exp(-300 / tau)))
    # without the release (the default) the whole surplus meets the feedback at once
    b = _law(warm_up_feedback=0.0, soc_integral_gain=0.0)
    b(5.0, 0.70, warm_up=True)
    assert b(5.0, 0.70) == pytest.approx(c.equivalence_factor - c.soc_gain * 0.1)
    # a deficit is no surplus: below the target the feedback acts at once
    d = _law(warm_up_feedback=0.0, warm_up_release_s=tau, soc_integral_gain=0.0)
    d(5.0, 0.55, warm_up=True)
    assert d(5.0, 0.55) == pytest.approx(c.equivalence_factor + c.soc_gain * 0.05)
    # and a new episode starts with none
    a.reset()
    assert a(5.0, 0.70) == pytest.approx(c.equivalence_factor - c.soc_gain * 0.1)


def test_the_release_decays_with_the_control_step_and_restarts_with_each_warm_up():
    tau = 100.0
    a = _law(dt_s=2.0, warm_up_feedback=0.0, warm_up_release_s=tau, soc_integral_gain=0.0)
    c = a.law
    a(5.0, 0.60, warm_up=True)
    a(5.0, 0.70, warm_up=True)
    a.peek(5.0, 0.70)  # a look at the next step starts nothing
    assert a(5.0, 0.70) == pytest.approx(c.equivalence_factor)  # the surplus 0.1 released from here
    for _ in range(50):  # 100 s of 2 s steps: the surplus is 0.1 exp(-100 / tau)
        s = a(5.0, 0.70)
    assert s == pytest.approx(c.equivalence_factor - c.soc_gain * 0.1 * (1.0 - math.exp(-1.0)))
    # a second warm-up (the engine cooled in a long stop) holds the factor again, and its end
    # sets the surplus anew from the SOC it leaves
    assert a(5.0, 0.75, warm_up=True) == pytest.approx(c.equivalence_factor)
    assert a(5.0, 0.65) == pytest.approx(c.equivalence_factor)
    # reset forgets a warm-up in progress: no release at the next step
    a(5.0, 0.60, warm_up=True)
    a.reset()
    assert a(5.0, 0.70) == pytest.approx(c.equivalence_factor - c.soc_gain * 0.1)


@pytest.mark.parametrize("vehicle, fuel_kg", [("escape_hybrid_2005", 0.12454985778027768),
                                              ("prius_2010", 0.0810962175839187)])
def test_without_its_warm_up_terms_ecms_drives_as_before_them(vehicle, fuel_kg):
    """The fuel of the shipped ECMS of commit 48f7b4a, before the warm-up terms, on the cold
    stop-and-go test (held on almost throughout): the terms at 1 and 0 give it back (on the 24
    power levels it took then)."""
    from hev_agents.ecms import ECMS, load_ecms_config

    config = dataclasses.replace(load_ecms_config(vehicle=vehicle), warm_up_feedback=1.0, warm_up_release_s=0.0,
                                 power_levels=24)
    assert hev_env.simulate(vehicle, "stop_and_go", ECMS(config)).metrics["fuel_kg"] == pytest.approx(fuel_kg, rel=1e-9)
    assert hev_env.simulate(vehicle, "stop_and_go", "ecms").metrics["fuel_kg"] != pytest.approx(fuel_kg, rel=1e-3)


def test_a_whole_law_is_read_as_it_is_and_fewer_terms_change_the_shipped_one():
    from hev_agents.policy import with_whole_law
    from hev_env.control.equivalence_law import SHIPPED_LAWS
    from hev_env.envs import PowerSplitHEVEnv

    six = {k: v for k, v in dataclasses.asdict(SHIPPED_LAWS["prius_2010"]).items() if not k.startswith("warm_up")}
    for vehicle in ("escape_hybrid_2005", "prius_2010", "my_car"):  # (a whole law needs no shipped one)
        law = shipped_law(vehicle, six)
        assert (law.equivalence_factor, law.warm_up_feedback, law.warm_up_release_s) == (2.75, 1.0, 0.0)
    with pytest.warns(UserWarning, match="without its warm-up terms: they take warm_up_feedback=1, warm_up_release_s=0"):
        env = PowerSplitHEVEnv(action_mode="equivalence_residual", equivalence_law=six)  # a resumed old run's config
    assert (env.law.warm_up_feedback, env.law.warm_up_release_s) == (1.0, 0.0)
    recorded = with_whole_law({"action_mode": "equivalence_residual", "equivalence_law": six}, "escape_hybrid_2005")
    assert recorded["equivalence_law"] == {**six, "warm_up_feedback": 1.0, "warm_up_release_s": 0.0}
    changed = with_whole_law({"action_mode": "equivalence_residual", "equivalence_law": {"soc_gain": 10.0}}, "prius_2010")
    assert changed["equivalence_law"] == {**dataclasses.asdict(SHIPPED_LAWS["prius_2010"]), "soc_gain": 10.0}
