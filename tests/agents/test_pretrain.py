"""Learning from the DP: the labels are the optimum's own choices (replayed without noise they burn
the DP's fuel), its costate is an equivalence factor that rises as the SOC falls, cloning fits
them, and ``hev train --pretrain dp`` records and evaluates the clone before RL."""

import json

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

import hev_env  # noqa: E402
from hev_agents.demonstrations import collect  # noqa: E402
from hev_agents.dp import solve  # noqa: E402
from hev_agents.training import train  # noqa: E402
from hev_env.errors import ConfigError  # noqa: E402

CONFIG = ("ppo:\n  n_steps: 64\n  batch_size: 64\n  n_epochs: 1\n  normalize: true\n  n_envs: 2\n"
          "  total_timesteps: 128\n  env_kwargs: {cycle: random, training_cycles: [stop_and_go]}\n"
          "  eval_cycles: [hwfet]\n  validation_cycles: ['synthetic:1']\n  eval_freq: 1000\n"
          "  pretrain: dp\n  pretrain_episodes: 2\n  pretrain_epochs: 5\n")


@pytest.fixture(scope="module")
def stop_and_go_dp():
    vehicle = hev_env.load_vehicle("escape_hybrid_2005")
    return solve(vehicle, hev_env.load_cycle("stop_and_go"), 1.0, 0.6)


def test_the_costate_is_an_equivalence_factor_that_rises_as_the_soc_falls(stop_and_go_dp):
    sol = stop_and_go_dp
    k = sol.stages.n // 3
    s = [sol.equivalence_factor(k, soc) for soc in (0.5, 0.6, 0.7)]
    assert s[0] > s[1] > s[2]  # the cost-to-go is convex in SOC: charge is worth more when there is less
    assert 2.0 < s[1] < 4.0  # J of fuel per J of battery chemical energy: about the engine path's efficiency ratio
    # at the start it is the marginal fuel of SOC the DP reports, in energy units
    m = sol.stages.model
    joules = sol.marginal_fuel_kg_per_soc() * m.lhv / (m.capacity_ah * 3600.0 * float(m.battery_tables(0.6)[0]))
    start = sol.stages.warm_temp_grid_c[0]  # (a cold start: the engine held on at its start temperature)
    assert sol.equivalence_factor(-1, 0.6, engine_temp_c=start, held=True) == pytest.approx(joules, rel=0.03)
    assert np.isnan(sol.equivalence_factor(k, sol.stages.soc_grid[0]))  # off the grid's reach


@pytest.mark.parametrize("mode, within", [("engine_power", 0.001), ("torque_split", 0.02), ("equivalence_factor", 0.03),
                                          ("equivalence_factor_soc", 0.03), ("equivalence_residual", 0.03)])
def test_noiseless_labels_drive_the_dp_run(mode, within):
    demos = collect({"cycle": "stop_and_go", "action_mode": mode}, 1, 0, noise_std=0.0)
    e = demos.episodes[0]
    assert e["steps"] == demos.observations.shape[0] == demos.actions.shape[0] and demos.episode_ends[-1]
    assert e["executed_l_per_100km"] == pytest.approx(e["dp_l_per_100km"], rel=within)
    assert np.all(np.abs(demos.actions) <= 1.0)


def test_noise_takes_the_car_off_the_optimal_path():
    exact = collect({"cycle": "stop_and_go"}, 1, 0, noise_std=0.0)
    noisy = collect({"cycle": "stop_and_go"}, 1, 0, noise_std=0.2)
    assert not np.allclose(exact.observations, noisy.observations)
    assert noisy.episodes[0]["executed_l_per_100km"] > exact.episodes[0]["executed_l_per_100km"]


def test_cloning_fits_the_labels_and_sets_the_normalisation():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from hev_agents.pretrain import clone

    demos = collect({"cycle": "stop_and_go"}, 2, 0, noise_std=0.1)
    venv = VecNormalize(DummyVecEnv([lambda: hev_env.envs.PowerSplitHEVEnv(cycle="stop_and_go")]))
    model = PPO("MlpPolicy", venv, seed=0, n_steps=64)
    record = clone(model, venv, demos, epochs=400, learning_rate=1e-3, seed=0)  # (one batch an epoch)
    assert record["action_mse_after"] < 0.3 * record["action_mse_before"]
    assert record["value_mse_after"] < record["value_mse_before"]
    np.testing.assert_allclose(venv.obs_rms.mean, demos.observations.mean(axis=0), rtol=1e-6, atol=1e-6)
    predicted, _ = model.predict(venv.normalize_obs(demos.observations), deterministic=True)
    assert np.mean((predicted - demos.actions) ** 2) < 0.3 * np.mean((demos.actions - demos.actions.mean(0)) ** 2)


def test_train_pretrain_dp_records_and_evaluates_the_clone(tmp_path):
    config = tmp_path / "hp.yml"
    config.write_text(CONFIG)
    out = train("ppo", tmp_path / "r", config=config, progress=False)
    record = yaml.safe_load((out / "pretrain.yaml").read_text())
    assert record["source"] == "dp" and record["episodes"] == 2 and record["cycles"] == ["stop_and_go"]
    assert record["behaviour_cloning"]["action_mse_after"] < record["behaviour_cloning"]["action_mse_before"]
    with np.load(out / "demonstrations.npz", allow_pickle=False) as d:
        assert d["observations"].shape[0] == record["steps"] == d["actions"].shape[0]
    rows = (out / "eval.csv").read_text().splitlines()[1:]
    assert rows[0].startswith("0,hwfet") and any(r.startswith("0,synthetic:1") for r in rows)  # the clone itself
    assert json.loads((out / "policy.json").read_text())["timesteps"] == 128
    with pytest.raises(ConfigError, match="--pretrain"):
        train("ppo", out, resume=True, timesteps=256, progress=False, hyper_overrides={"pretrain": "dp"})


@pytest.mark.parametrize("text, words", [
    ("ppo:\n  pretrain: bc\n", "pretrain = 'bc' is not allowed"),
    ("ppo:\n  pretrain: dp\n  pretrain_episodes: 0\n", "pretrain_episodes = 0"),
    ("ppo:\n  pretrain: dp\n  pretrain_noise: 2\n", "pretrain_noise = 2"),
    ("sac:\n  pretrain: dp\n", "sac is not supported"),
    ("ppo:\n  pretrain: dp\n  env_kwargs: {continuous: false}\n", "continuous: false is not supported"),
    ("ppo:\n  pretrain: dp\n  gamma: 1.0\n", "needs gamma < 1"),
])
def test_bad_pretrain_settings_are_refused_before_anything_runs(tmp_path, text, words):
    config = tmp_path / "hp.yml"
    config.write_text(text)
    with pytest.raises(ConfigError, match=words):
        train(text.split(":")[0], tmp_path / "r", config=config, timesteps=64, progress=False)
    assert not (tmp_path / "r").exists()


def test_the_discrete_action_space_cannot_be_cloned():
    with pytest.raises(ConfigError, match="discrete"):
        collect({"cycle": "stop_and_go", "continuous": False}, 1, 0)


@pytest.mark.parametrize("soc", [0.45, 0.6, 0.75])
def test_soc_reference_labels_give_the_costate_factor_away_from_the_middle(soc):
    """The two numbers of an equivalence_factor_soc label execute the DP's factor at the car's SOC."""
    from hev_agents.demonstrations import _label
    from hev_agents.dp import DynamicProgramming
    from hev_env.envs import PowerSplitHEVEnv

    env = PowerSplitHEVEnv(cycle="udds", action_mode="equivalence_factor_soc", soc_initial=soc)
    env.reset(seed=0)
    dp = DynamicProgramming()
    dp.reset(env._episode_vehicle, env.session.cycle, 1.0)
    inputs = env.supervisory_input()
    label = _label(env, dp, inputs)
    want = dp.solution.equivalence_factor(0, soc, engine_temp_c=inputs.engine_temp_c, held=inputs.warm_up)
    assert inputs.warm_up and 1.0 < want < 5.0  # (a cold start: the engine held on)
    assert env.actions.equivalence(label, soc) == pytest.approx(want, rel=1e-5)


def test_a_stop_while_pretraining_saves_nothing_to_resume_and_the_run_starts_again(tmp_path, monkeypatch):
    """A checkpoint of the uncloned model would let --resume skip the cloning."""
    import hev_agents.demonstrations as demonstrations
    import hev_agents.training as training

    real = demonstrations.collect

    def stopped(env_kwargs, episodes, seed, noise_std=0.1, progress=None):
        training._STOP_REQUESTED.append(2)  # Ctrl-C, as the handler records it
        progress(1, episodes)  # the next demonstration's report takes the stop
        return real(env_kwargs, episodes, seed, noise_std, progress)

    config = tmp_path / "hp.yml"
    config.write_text(CONFIG)
    monkeypatch.setattr(demonstrations, "collect", stopped)
    with pytest.raises(KeyboardInterrupt):
        train("ppo", tmp_path / "r", config=config, progress=False)
    assert not (tmp_path / "r" / "checkpoint").exists() and not (tmp_path / "r" / "pretrain.yaml").exists()
    monkeypatch.setattr(demonstrations, "collect", real)
    out = train("ppo", tmp_path / "r", config=config, progress=False)  # the same command again
    assert (out / "pretrain.yaml").is_file() and (out / "policy.json").is_file()


@pytest.mark.parametrize("argv, words", [
    (["--pretrain-episodes", "4"], "--pretrain-episodes goes with --pretrain dp"),
    (["--pretrain", "dp", "--pretrain-episodes", "0"], "expected a whole number >= 1"),
    (["--pretrain", "dp", "--algo", "sac"], "not for --algo sac"),
    (["--pretrain", "dp", "--algo", "rllib-ppo"], "not for --algo rllib-ppo"),
])
def test_the_command_line_refuses_pretraining_it_cannot_do(tmp_path, capsys, argv, words):
    from hev_agents.cli import main

    assert main(["train", "--out", str(tmp_path / "r"), "--timesteps", "64", *argv]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and not (tmp_path / "r").exists()
