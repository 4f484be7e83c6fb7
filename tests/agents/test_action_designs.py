"""The equivalence_factor action design: the agent sets ECMS's factor, ECMS's minimisation picks
the operating point (hev_env.control.equivalent_fuel, shared with hev_agents.ecms)."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import hev_env
from hev_agents.ecms import ECMS, load_ecms_config
from hev_agents.learned import LearnedController
from hev_agents.policy import export_layers
from hev_env.envs import PowerSplitHEVEnv, PowerSplitHEVVectorEnv
from hev_env.errors import ConfigError

CYCLE = "stop_and_go"


def fixed_ecms(s: float) -> ECMS:
    """ECMS with a constant factor: no SOC feedback."""
    return ECMS(dataclasses.replace(load_ecms_config(), equivalence_factor=s, soc_gain=0.0, soc_integral_gain=0.0))


def test_a_constant_action_drives_as_ecms_with_that_constant_factor():
    env = PowerSplitHEVEnv(cycle=CYCLE, action_mode="equivalence_factor")
    assert env.action_space.shape == (1,)
    env.reset(seed=0)
    requests, done = [], False
    while not done:  # a0 = 0: s = 3
        _, _, term, trunc, info = env.step(np.array([0.0], dtype=np.float32))
        requests.append((info["engine_power_request_w"], info["gen_brake_request"]))
        done = term or trunc
    result = hev_env.simulate(cycle=CYCLE, controller=fixed_ecms(3.0))
    want = list(zip(result.trace["engine_power_request_kw"] * 1e3, result.trace["gen_brake_engaged"]))
    assert [r[0] for r in requests] == pytest.approx([w[0] for w in want], rel=1e-12)
    assert env.session.metrics()["fuel_kg"] == result.metrics["fuel_kg"]
    assert sum(r[0] > 0 for r in requests) > 10  # the engine ran


def batch_against_single_envs(mode: str) -> PowerSplitHEVVectorEnv:
    """Two vehicles of ``mode`` batched and as single envs, 40 random steps equal to the last bit
    (tests.envs.test_vector's comparison); the batch, for more checks."""
    from tests.envs.test_vector import assert_same

    kw = dict(cycle=CYCLE, action_mode=mode, randomize={"soc_initial": (0.5, 0.7)})
    vec = PowerSplitHEVVectorEnv(2, **kw)
    ref = gym.vector.SyncVectorEnv([lambda: PowerSplitHEVEnv(**kw) for _ in range(2)])
    assert_same(vec.reset(seed=4), ref.reset(seed=4))
    rng = np.random.default_rng(5)
    for t in range(40):
        actions = rng.uniform(-1.0, 1.0, size=(2, *vec.single_action_space.shape)).astype(np.float32)
        assert_same(vec.step(actions), ref.step(actions), f"step {t}")
    return vec


def test_the_batch_computes_what_single_envs_compute():
    vec = batch_against_single_envs("equivalence_factor")
    with pytest.raises(ConfigError, match=r"expected numbers of shape \(2, 1\)"):
        vec.step(np.zeros((2, 2), dtype=np.float32))


def test_a_trained_policy_of_this_design_drives_through_the_same_minimisation(tmp_path):
    env = PowerSplitHEVEnv(cycle=CYCLE, action_mode="equivalence_factor")
    # a policy whose action is always 0.5: s = 1 + 1.5 * 2 = 4
    weights = [(np.zeros((1, 18)), np.array([0.5]))]
    export_layers(tmp_path, "ppo", weights, ["identity"], "clip", env.action_space, 18, None,
                  {"vehicle": "escape_hybrid_2005", "control_dt_s": 1.0, "env_kwargs": {"action_mode": "equivalence_factor"}})
    learned = hev_env.simulate(cycle=CYCLE, controller=LearnedController(tmp_path))
    assert learned.metrics["fuel_kg"] == hev_env.simulate(cycle=CYCLE, controller=fixed_ecms(4.0)).metrics["fuel_kg"]
    with pytest.raises(ConfigError, match="an action is an equivalence factor, not a command"):
        env.action_for(hev_env.control.SupervisoryCommand(1000.0, False))


def soc_feedback_ecms(s0: float, reference: float) -> ECMS:
    """ECMS with proportional SOC feedback to a fixed reference (no integral, no lowering at speed)."""
    return ECMS(dataclasses.replace(load_ecms_config(), equivalence_factor=s0, soc_gain=20.0, soc_integral_gain=0.0,
                                    soc_target=reference, regen_reserve=0.0))


def test_with_its_soc_reference_a_constant_action_is_ecms_with_those_settings():
    env = PowerSplitHEVEnv(cycle=CYCLE, action_mode="equivalence_factor_soc", soc_initial=0.55)
    assert env.action_space.shape == (2,)
    env.reset(seed=0)
    requests, done = [], False
    while not done:  # a0 = -0.2: s0 = 2.6; a1 = 0.5: the reference 0.7
        _, _, term, trunc, info = env.step(np.array([-0.2, 0.5], dtype=np.float32))
        requests.append(info["engine_power_request_w"])
        done = term or trunc
    result = hev_env.simulate(cycle=CYCLE, controller=soc_feedback_ecms(2.6, 0.7), soc_initial=0.55)
    assert requests == pytest.approx(list(result.trace["engine_power_request_kw"] * 1e3), rel=1e-9, abs=1e-6)
    assert env.session.metrics()["fuel_kg"] == pytest.approx(result.metrics["fuel_kg"], rel=1e-12)
    # the feedback: below its reference the car charges, so the SOC rises towards it
    assert env.session.metrics()["soc_final"] > 0.55


def test_the_batch_and_a_policy_of_the_soc_reference_design_agree_with_single_envs(tmp_path):
    vec = batch_against_single_envs("equivalence_factor_soc")
    weights = [(np.zeros((2, 18)), np.array([-0.2, 0.5]))]
    export_layers(tmp_path, "ppo", weights, ["identity"], "clip", vec.single_action_space, 18, None,
                  {"vehicle": "escape_hybrid_2005", "control_dt_s": 1.0,
                   "env_kwargs": {"action_mode": "equivalence_factor_soc"}})
    learned = hev_env.simulate(cycle=CYCLE, controller=LearnedController(tmp_path))
    want = hev_env.simulate(cycle=CYCLE, controller=soc_feedback_ecms(2.6, 0.7)).metrics["fuel_kg"]
    assert learned.metrics["fuel_kg"] == pytest.approx(want, rel=1e-12)
