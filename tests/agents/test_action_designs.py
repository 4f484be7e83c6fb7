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
from hev_env.control.supervisory import CANDIDATE_POWER_LEVELS
from hev_env.envs import PowerSplitHEVEnv, PowerSplitHEVVectorEnv
from hev_env.errors import ConfigError

CYCLE = "stop_and_go"


def env_config(vehicle: str = "escape_hybrid_2005", **changes):
    """The shipped ECMS settings of ``vehicle`` on the environment's candidate set (``power_levels``
    24 by default, where ECMS's own file takes 96), with ``changes``."""
    return dataclasses.replace(load_ecms_config(vehicle=vehicle), power_levels=CANDIDATE_POWER_LEVELS, **changes)


def fixed_ecms(s: float) -> ECMS:
    """ECMS with a constant factor: no SOC feedback."""
    return ECMS(env_config(equivalence_factor=s, soc_gain=0.0, soc_integral_gain=0.0))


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


def batch_against_single_envs(mode: str, steps: int = 40, seed: int = 5, **extra) -> PowerSplitHEVVectorEnv:
    """Two vehicles of ``mode`` batched and as single envs, ``steps`` random steps equal to the last
    bit (tests.envs.test_vector's comparison); the batch, for more checks."""
    from tests.envs.test_vector import assert_same

    kw = dict(cycle=CYCLE, action_mode=mode, randomize={"soc_initial": (0.5, 0.7)}, **extra)
    vec = PowerSplitHEVVectorEnv(2, **kw)
    ref = gym.vector.SyncVectorEnv([lambda: PowerSplitHEVEnv(**kw) for _ in range(2)])
    assert_same(vec.reset(seed=4), ref.reset(seed=4))
    rng = np.random.default_rng(seed)
    for t in range(steps):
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
    # one trained on a finer candidate set records it and drives on it
    export_layers(tmp_path / "fine", "ppo", weights, ["identity"], "clip", env.action_space, 18, None,
                  {"vehicle": "escape_hybrid_2005", "control_dt_s": 1.0,
                   "env_kwargs": {"action_mode": "equivalence_factor", "power_levels": 96}})
    fine = LearnedController(tmp_path / "fine")
    assert fine.design_kwargs["power_levels"] == 96
    want = ECMS(dataclasses.replace(env_config(equivalence_factor=4.0, soc_gain=0.0, soc_integral_gain=0.0),
                                    power_levels=96))
    fuel = hev_env.simulate(cycle=CYCLE, controller=fine).metrics["fuel_kg"]
    assert fuel == hev_env.simulate(cycle=CYCLE, controller=want).metrics["fuel_kg"] != learned.metrics["fuel_kg"]
    export_layers(tmp_path / "bad", "ppo", weights, ["identity"], "clip", env.action_space, 18, None,
                  {"vehicle": "escape_hybrid_2005", "control_dt_s": 1.0,
                   "env_kwargs": {"action_mode": "equivalence_factor", "power_levels": 1}})
    with pytest.raises(ConfigError, match=r"bad: power_levels = 1 is not allowed: expected a whole number 2 to 200"):
        hev_env.simulate(cycle=CYCLE, controller=LearnedController(tmp_path / "bad"))
    export_layers(tmp_path / "none", "ppo", weights, ["identity"], "clip", env.action_space, 18, None,
                  {"vehicle": "escape_hybrid_2005", "control_dt_s": 1.0,
                   "env_kwargs": {"action_mode": "equivalence_factor", "power_levels": None}})
    with pytest.raises(ConfigError, match=r"none: power_levels = None is not allowed"):
        LearnedController(tmp_path / "none")
    with pytest.raises(ConfigError, match="power_levels = 2.5 is not allowed"):
        PowerSplitHEVEnv(cycle=CYCLE, action_mode="equivalence_factor", power_levels=2.5)
    with pytest.raises(ConfigError, match="an action is an equivalence factor, not a command"):
        env.action_for(hev_env.control.SupervisoryCommand(1000.0, False))


def soc_feedback_ecms(s0: float, reference: float) -> ECMS:
    """ECMS with proportional SOC feedback to a fixed reference (no integral, no lowering at speed,
    the feedback acting through the warm-up as well)."""
    return ECMS(env_config(equivalence_factor=s0, soc_gain=20.0, soc_integral_gain=0.0, soc_target=reference,
                           regen_reserve=0.0, warm_up_feedback=1.0, warm_up_release_s=0.0))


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


def shifted_ecms(change: float, vehicle: str = "escape_hybrid_2005") -> ECMS:
    """The shipped ECMS of ``vehicle`` with its base factor s0 moved by ``change``."""
    return ECMS(env_config(vehicle, equivalence_factor=load_ecms_config(vehicle=vehicle).equivalence_factor + change))


def _drive(env, a0: float):
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(np.array([a0], dtype=np.float32))
        done = term or trunc
    return env.session.metrics()


@pytest.mark.parametrize("vehicle", ["escape_hybrid_2005", "prius_2010"])
def test_a_zero_residual_is_the_shipped_ecms_of_the_vehicle(vehicle):
    env = PowerSplitHEVEnv(cycle=CYCLE, vehicle=vehicle, action_mode="equivalence_residual")
    m = _drive(env, 0.0)
    want = hev_env.simulate(vehicle, CYCLE, ECMS(env_config(vehicle))).metrics
    assert (m["fuel_kg"], m["soc_final"]) == (want["fuel_kg"], want["soc_final"])  # to the last bit
    # on ECMS's own candidate set it is the shipped ECMS itself
    m = _drive(PowerSplitHEVEnv(cycle=CYCLE, vehicle=vehicle, action_mode="equivalence_residual",
                                power_levels=load_ecms_config(vehicle=vehicle).power_levels), 0.0)
    want = hev_env.simulate(vehicle, CYCLE, ECMS()).metrics
    assert (m["fuel_kg"], m["soc_final"]) == (want["fuel_kg"], want["soc_final"])


def test_a_residual_moves_the_laws_factor_by_half_the_action():
    env = PowerSplitHEVEnv(cycle="udds", action_mode="equivalence_residual")
    up, down = _drive(env, 0.6), _drive(env, -0.6)  # s0 + 0.3 and s0 - 0.3, the SOC feedback kept
    for m, change in ((up, 0.3), (down, -0.3)):
        want = hev_env.simulate(cycle="udds", controller=shifted_ecms(change)).metrics
        assert m["fuel_kg"] == pytest.approx(want["fuel_kg"], rel=1e-9)  # (the sum's rounding differs)
    assert up["soc_final"] > down["soc_final"] and up["fuel_kg"] > down["fuel_kg"]  # a dearer battery charges


def test_the_batch_and_a_residual_policy_agree_with_single_envs_and_ecms(tmp_path):
    from hev_agents.policy import with_whole_law
    from hev_agents.training import _policy_meta, _run_params
    from hev_env.control.equivalence_law import SHIPPED_LAWS
    from hev_env.yaml_files import read_yaml_file

    vec = batch_against_single_envs("equivalence_residual")
    # a new run writes the whole law to config.yaml, so a resumed run and its policy keep it
    with pytest.warns(UserWarning, match="not held out"):  # (the default training cycles hold the UDDS)
        params = _run_params("ppo", tmp_path / "run", None, {"env_kwargs": {"action_mode": "equivalence_residual"}}, 0,
                             False)
    whole = dataclasses.asdict(SHIPPED_LAWS["escape_hybrid_2005"])
    assert read_yaml_file(tmp_path / "run" / "config.yaml")["env_kwargs"]["equivalence_law"] == whole
    meta = _policy_meta(params)
    assert meta["env_kwargs"]["equivalence_law"] == whole
    weights = [(np.zeros((1, 18)), np.array([0.6]))]
    export_layers(tmp_path / "a", "ppo", weights, ["identity"], "clip", vec.single_action_space, 18, None, meta)
    learned = hev_env.simulate(cycle=CYCLE, controller=LearnedController(tmp_path / "a"))
    want = hev_env.simulate(cycle=CYCLE, controller=shifted_ecms(0.3)).metrics["fuel_kg"]
    assert learned.metrics["fuel_kg"] == pytest.approx(want, rel=1e-9)
    # a policy trained on another law (an earlier ECMS tuning) keeps driving by it
    old = {"equivalence_factor": 2.65, "soc_gain": 20.0, "regen_reserve": 0.5}
    kwargs = with_whole_law({"action_mode": "equivalence_residual", "equivalence_law": old}, "escape_hybrid_2005")
    meta = {**meta, "env_kwargs": kwargs}
    export_layers(tmp_path / "b", "ppo", weights, ["identity"], "clip", vec.single_action_space, 18, None, meta)
    learned = hev_env.simulate(cycle=CYCLE, controller=LearnedController(tmp_path / "b"))
    config = env_config(**{**old, "equivalence_factor": 2.65 + 0.3})
    want = hev_env.simulate(cycle=CYCLE, controller=ECMS(config)).metrics["fuel_kg"]
    assert learned.metrics["fuel_kg"] == pytest.approx(want, rel=1e-9)
    # one recorded before the law had its warm-up terms (six terms) keeps its feedback through the warm-up
    six = {k: v for k, v in whole.items() if not k.startswith("warm_up")}
    export_layers(tmp_path / "d", "ppo", weights, ["identity"], "clip", vec.single_action_space, 18, None,
                  {**meta, "env_kwargs": {"action_mode": "equivalence_residual", "equivalence_law": six}})
    learned = hev_env.simulate(cycle=CYCLE, controller=LearnedController(tmp_path / "d")).metrics["fuel_kg"]
    config = env_config(equivalence_factor=whole["equivalence_factor"] + 0.3, warm_up_feedback=1.0,
                        warm_up_release_s=0.0)
    assert learned == pytest.approx(hev_env.simulate(cycle=CYCLE, controller=ECMS(config)).metrics["fuel_kg"], rel=1e-9)
    held = hev_env.simulate(cycle=CYCLE, controller=shifted_ecms(0.3)).metrics["fuel_kg"]
    assert learned != pytest.approx(held, rel=1e-6)  # (the cold stop-and-go is warm-up throughout)
    # one without a recorded law drives by today's shipped one, and says so
    export_layers(tmp_path / "c", "ppo", weights, ["identity"], "clip", vec.single_action_space, 18, None,
                  {**meta, "env_kwargs": {"action_mode": "equivalence_residual"}})
    with pytest.warns(UserWarning, match="records no equivalence_law"):
        hev_env.simulate(cycle=CYCLE, controller=LearnedController(tmp_path / "c"))


def test_a_rejected_action_leaves_the_law_and_the_episode_as_they_were():
    env = PowerSplitHEVEnv(cycle=CYCLE, action_mode="equivalence_residual")
    ref = PowerSplitHEVEnv(cycle=CYCLE, action_mode="equivalence_residual")
    env.reset(seed=0), ref.reset(seed=0)
    for t in range(60):
        if t == 30:
            with pytest.raises(ConfigError, match="is not allowed"):
                env.step(np.array([np.nan], dtype=np.float32))
        a = np.array([0.3], dtype=np.float32)
        obs, reward, *_ = env.step(a)
        want, want_reward, *_ = ref.step(a)
        np.testing.assert_array_equal(obs, want)
        assert reward == want_reward


def test_the_residual_law_restarts_with_each_episode_of_the_batch():
    """Over three stop-and-go episodes per vehicle (153 steps each, next-step autoreset) the
    batch's observations and rewards equal single envs' to the last bit."""
    batch_against_single_envs("equivalence_residual", steps=3 * 154, seed=6)


def test_the_shipped_laws_are_the_shipped_ecms_settings():
    from hev_agents.ecms import law_of
    from hev_env.control.equivalence_law import SHIPPED_LAWS

    assert set(SHIPPED_LAWS) == set(hev_env.vehicle_names())  # every shipped vehicle has its ECMS law
    for vehicle, law in SHIPPED_LAWS.items():
        assert law_of(load_ecms_config(vehicle=vehicle)) == law, vehicle


def test_bad_equivalence_laws_are_refused():
    from hev_env.control.equivalence_law import shipped_law

    with pytest.raises(ConfigError, match="does not take it"):
        PowerSplitHEVEnv(action_mode="equivalence_factor", equivalence_law={"soc_gain": 10.0})
    with pytest.raises(ConfigError, match="equivalence_law: soc_gian is not a known key; did you mean 'soc_gain'"):
        PowerSplitHEVEnv(action_mode="equivalence_residual", equivalence_law={"soc_gian": 10.0})
    with pytest.raises(ConfigError, match="soc_gain = -1 is not allowed: expected a number >= 0"):
        PowerSplitHEVEnv(action_mode="equivalence_residual", equivalence_law={"soc_gain": -1})
    with pytest.raises(ConfigError, match="soc_target = 7.0 is not allowed: expected a number >= 0 and <= 1"):
        shipped_law("escape_hybrid_2005", {"soc_target": 7.0})
    with pytest.raises(ConfigError, match="equivalence_factor = inf is not allowed: expected a finite value, a number > 0"):
        shipped_law("escape_hybrid_2005", {"equivalence_factor": float("inf")})
    with pytest.raises(ConfigError, match="'my_car' has no shipped ECMS law .* give equivalence_law with all of equivalence_factor"):
        shipped_law("my_car", {"equivalence_factor": 2.5, "soc_gain": 10.0})
    with pytest.raises(ConfigError, match="equivalence_factor = 'x' is not allowed"):
        shipped_law("my_car", {"equivalence_factor": "x", "soc_gain": 1, "soc_integral_gain": 0, "soc_integral_limit": 0,
                               "soc_target": 0.6, "regen_reserve": 0.5})
    law = shipped_law("my_car", {"equivalence_factor": 2.5, "soc_gain": 10.0, "soc_integral_gain": 0.0,
                                 "soc_integral_limit": 0.0, "soc_target": 0.6, "regen_reserve": 0.5})
    assert law.soc_gain == 10.0
    env = PowerSplitHEVEnv(action_mode="equivalence_residual", equivalence_law={"soc_gain": 10.0})
    assert env.law.soc_gain == 10.0 and env.law.equivalence_factor == load_ecms_config().equivalence_factor


def test_a_lagged_factor_follows_its_action_at_the_lags_rate(tmp_path):
    from hev_env.envs.actions import FactorChooser

    # a constant action: the lag starts at its first input, so nothing changes
    lagged = PowerSplitHEVEnv(cycle=CYCLE, action_mode="equivalence_factor", factor_time_constant_s=10.0)
    plain = PowerSplitHEVEnv(cycle=CYCLE, action_mode="equivalence_factor")
    assert _drive(lagged, 0.2)["fuel_kg"] == _drive(plain, 0.2)["fuel_kg"]
    # a step in the action: the chooser's factor covers dt / (tau + dt) of the way each step
    env = PowerSplitHEVEnv(cycle=CYCLE, action_mode="equivalence_factor")
    env.reset(seed=0)
    chooser = FactorChooser(env.actions, env.vehicle, 1.0, time_constant_s=3.0)
    seen = []
    chooser.chooser.choose = lambda inputs, s: seen.append(s)
    for a0 in (-0.5, 0.5, 0.5, 0.5):  # s = 2 then 4
        chooser.choose(env._inputs, np.array([a0], dtype=np.float32))
    assert seen == pytest.approx([2.0, 2.5, 2.875, 3.15625])
    batch_against_single_envs("equivalence_residual", factor_time_constant_s=5.0)
    # a policy records it and drives with it
    weights = [(np.zeros((1, 18)), np.array([0.5]))]
    export_layers(tmp_path, "ppo", weights, ["identity"], "clip", env.action_space, 18, None,
                  {"vehicle": "escape_hybrid_2005", "control_dt_s": 1.0,
                   "env_kwargs": {"action_mode": "equivalence_factor", "factor_time_constant_s": 10.0}})
    learned = LearnedController(tmp_path)
    hev_env.simulate(cycle=CYCLE, controller=learned)
    assert learned._chooser.share == pytest.approx(1.0 / 11.0)


@pytest.mark.parametrize("kwargs, words", [
    ({"action_mode": "engine_power", "factor_time_constant_s": 5.0}, "does not take it"),
    ({"action_mode": "equivalence_factor", "factor_time_constant_s": -1.0}, "expected a finite number >= 0"),
    ({"action_mode": "equivalence_factor", "factor_time_constant_s": "5"}, "expected a finite number >= 0"),
])
def test_bad_factor_lags_are_refused(kwargs, words):
    with pytest.raises(ConfigError, match=words):
        PowerSplitHEVEnv(**kwargs)


def test_dp_labels_refuse_a_lagged_factor():
    from hev_agents.demonstrations import collect

    with pytest.raises(ConfigError, match="does not take factor_time_constant_s"):
        collect({"cycle": CYCLE, "action_mode": "equivalence_factor", "factor_time_constant_s": 5.0}, 1, 0)


def test_a_lagged_policy_drives_as_the_lagged_env_and_restarts_each_episode(tmp_path):
    # a warm engine: while a cold one warms up, the shipped law's factor holds still and a lag has nothing to slow
    kw = dict(cycle=CYCLE, action_mode="equivalence_residual", factor_time_constant_s=np.float32(10.0), engine_temp_c=90.0)
    env = PowerSplitHEVEnv(**kw)
    first, second = _drive(env, 0.4), _drive(env, 0.4)  # the lag restarts with the episode
    assert first["fuel_kg"] == second["fuel_kg"]
    # with the lag, a0 = 0 is no longer the shipped ECMS: the lag slows its SOC feedback too
    ecms = hev_env.simulate(cycle=CYCLE, controller=ECMS(env_config()), engine_temp_c=90.0).metrics["fuel_kg"]
    assert _drive(env, 0.0)["fuel_kg"] != pytest.approx(ecms, rel=1e-6)
    weights = [(np.zeros((1, 18)), np.array([0.4]))]
    from hev_agents.policy import with_whole_law

    design = with_whole_law({"action_mode": "equivalence_residual", "factor_time_constant_s": 10.0}, "escape_hybrid_2005")
    export_layers(tmp_path, "ppo", weights, ["identity"], "clip", env.action_space, 18, None,
                  {"vehicle": "escape_hybrid_2005", "control_dt_s": 1.0, "env_kwargs": design})
    learned = LearnedController(tmp_path)
    assert learned.design_kwargs["factor_time_constant_s"] == 10.0  # what hev export-policy records
    assert hev_env.simulate(cycle=CYCLE, controller=learned, engine_temp_c=90.0).metrics["fuel_kg"] == pytest.approx(
        first["fuel_kg"], rel=1e-12)


def test_a_lag_recorded_with_another_design_or_pretraining_is_refused(tmp_path):
    from hev_agents.pretrain import settings

    space = PowerSplitHEVEnv().action_space
    export_layers(tmp_path, "ppo", [(np.zeros((2, 18)), np.zeros(2))], ["identity"], "clip", space, 18, None,
                  {"vehicle": "escape_hybrid_2005", "control_dt_s": 1.0,
                   "env_kwargs": {"action_mode": "engine_power", "factor_time_constant_s": 5.0}})
    with pytest.raises(ConfigError, match="factor_time_constant_s is recorded with action_mode 'engine_power'"):
        LearnedController(tmp_path)
    with pytest.raises(ConfigError, match="does not take factor_time_constant_s"):
        settings({"pretrain": "dp", "env_kwargs": {"action_mode": "equivalence_factor", "factor_time_constant_s": 5.0}})
