"""The safe policy format: read as data, never as code; a malformed file is one clear error; the
numpy forward pass is the network's."""

import base64
import json
import pickle
import shutil
import zipfile

import numpy as np
import pytest

from hev_agents.cli import main
from hev_agents.learned import LearnedController, shipped_policy_folder
from hev_agents.policy import POLICY_FILE, WEIGHTS_FILE, load_policy
from hev_env.errors import ConfigError


def _write(folder, meta, arrays):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / POLICY_FILE).write_text(json.dumps(meta))
    np.savez(folder / WEIGHTS_FILE, **arrays)
    return folder


def _meta(**over):
    meta = {"format": "hev_env.policy", "version": 1, "algo": "ppo", "layers": ["tanh", "identity"], "output": "clip",
            "action_space": {"type": "box", "low": [-1.0, -1.0], "high": [1.0, 1.0]}, "observation_size": 3,
            "normalization": {"clip_obs": 10.0, "epsilon": 1e-8}}
    meta.update(over)
    return meta


def _arrays(rng=np.random.default_rng(0)):
    return {"layer0_weight": rng.normal(size=(4, 3)), "layer0_bias": rng.normal(size=4),
            "layer1_weight": rng.normal(size=(2, 4)), "layer1_bias": rng.normal(size=2),
            "obs_mean": np.array([0.1, -0.2, 0.3]), "obs_var": np.array([1.0, 4.0, 0.25])}


def test_the_forward_pass_is_the_network_written_out(tmp_path):
    a = _arrays()
    policy = load_policy(_write(tmp_path / "p", _meta(), a))
    obs = np.array([0.5, 0.5, -0.5])
    z = (obs - a["obs_mean"]) / np.sqrt(a["obs_var"] + 1e-8)
    expected = np.clip(a["layer1_weight"] @ np.tanh(a["layer0_weight"] @ z + a["layer0_bias"]) + a["layer1_bias"], -1, 1)
    np.testing.assert_allclose(policy.act(obs), expected, rtol=1e-6)


def test_discrete_policies_take_the_argmax(tmp_path):
    a = _arrays()
    a["layer1_weight"], a["layer1_bias"] = np.eye(5, 4), np.array([0, 0, 0, 0, 100.0])
    meta = _meta(output="argmax", action_space={"type": "discrete", "n": 5})
    assert load_policy(_write(tmp_path / "d", meta, a)).act(np.zeros(3)) == 4


@pytest.mark.parametrize("change, words", [
    (lambda m, a: m.update(format="other"), "not a policy description"),
    (lambda m, a: m.update(version=7), "version 7"),
    (lambda m, a: m.update(layers=["sigmoid", "identity"]), "layers"),
    (lambda m, a: m.update(output="softmax"), "output"),
    (lambda m, a: a.pop("layer1_bias"), "layer 1"),
    (lambda m, a: a.update(layer0_weight=np.ones((4, 5))), "layer 0"),
    (lambda m, a: a.update(layer1_weight=np.full((2, 4), np.nan)), "non-finite"),
    (lambda m, a: a.pop("obs_var"), "statistics"),
    (lambda m, a: m.update(observation_size="3"), "observation_size"),
    (lambda m, a: m.update(action_space={"type": "box", "low": [-1], "high": [1]}), "2 outputs"),
])
def test_malformed_policies_are_one_clear_error(tmp_path, change, words):
    meta, arrays = _meta(), _arrays()
    change(meta, arrays)
    folder = _write(tmp_path / "bad", meta, arrays)
    with pytest.raises(ConfigError, match=words):
        load_policy(folder)


def test_truncated_and_non_json_files_are_refused(tmp_path):
    folder = _write(tmp_path / "t", _meta(), _arrays())
    data = (folder / WEIGHTS_FILE).read_bytes()
    (folder / WEIGHTS_FILE).write_bytes(data[: len(data) // 2])
    with pytest.raises(ConfigError, match="cannot be read"):
        load_policy(folder)
    (folder / POLICY_FILE).write_text("{not json")
    with pytest.raises(ConfigError, match="not a policy description"):
        load_policy(folder)


class _Exploit:
    """Unpickling this writes a marker file: a stand-in for arbitrary code."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def test_an_object_array_in_the_weights_is_never_unpickled(tmp_path):
    marker = tmp_path / "pwned"
    a = _arrays()
    a["layer0_bias"] = np.array([_Exploit(marker)], dtype=object)
    folder = tmp_path / "o"
    folder.mkdir()
    (folder / POLICY_FILE).write_text(json.dumps(_meta()))
    np.savez(folder / WEIGHTS_FILE, **a)  # numpy pickles the object array inside the npz
    with pytest.raises(ConfigError, match="cannot be read"):
        load_policy(folder)
    assert not marker.exists()


def test_a_crafted_sb3_folder_runs_no_code_without_trust(tmp_path, capsys):
    """A model.zip whose data holds a pickled object, and a vecnormalize.pkl that is one."""
    marker = tmp_path / "pwned"
    folder = tmp_path / "evil"
    folder.mkdir()
    payload = base64.b64encode(pickle.dumps(_Exploit(marker))).decode()
    with zipfile.ZipFile(folder / "model.zip", "w") as z:
        z.writestr("data", json.dumps({"policy_class": {":type:": "x", ":serialized:": payload}}))
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(_Exploit(marker)))
    assert main(["simulate", "--cycle", "stop_and_go", "--controller", f"ppo:{folder}"]) == 2
    assert "can run code" in capsys.readouterr().err and not marker.exists()


@pytest.mark.parametrize("vehicle", ["escape_hybrid_2005", "prius_2010"])
def test_the_shipped_policies_are_in_the_safe_format_with_their_statistics(vehicle):
    folder = shipped_policy_folder(vehicle)
    assert not list(folder.rglob("*.zip")) and not list(folder.rglob("*.pkl")) and not list(folder.rglob("*.pt"))
    policy = load_policy(folder)
    assert policy.meta["vehicle"] == vehicle and policy.obs_mean is not None


def test_a_policy_without_its_statistics_is_refused(tmp_path):
    folder = tmp_path / "shipped"
    shutil.copytree(shipped_policy_folder(), folder)
    with np.load(folder / WEIGHTS_FILE) as w:
        arrays = {k: w[k] for k in w.files if not k.startswith("obs_")}
    np.savez(folder / WEIGHTS_FILE, **arrays)
    with pytest.raises(ConfigError, match="trained with normalised observations"):
        LearnedController(folder)


@pytest.mark.filterwarnings("ignore:.*unpickles it:UserWarning")  # (the file is this test's own)
def test_export_policy_takes_the_vehicle_and_control_step_its_run_recorded(tmp_path, capsys):
    """A residual run on the Prius with one law term changed: the exported policy records the
    Prius, its control step and the Prius's whole law under that term (not the default vehicle's);
    a --vehicle or --control-dt against the run's record is one clear error, status 2."""
    sb3 = pytest.importorskip("stable_baselines3")
    from hev_env.control.equivalence_law import SHIPPED_LAWS
    from hev_env.envs import PowerSplitHEVEnv

    env_kwargs = {"vehicle": "prius_2010", "cycle": "stop_and_go", "control_dt_s": 2.0,
                  "action_mode": "equivalence_residual", "equivalence_law": {"soc_gain": 30.0}}
    env = PowerSplitHEVEnv(**env_kwargs)
    run = tmp_path / "run"
    run.mkdir()
    sb3.PPO("MlpPolicy", env, n_steps=8, batch_size=8, device="cpu").save(str(run / "model.zip"))
    (run / "config.yaml").write_text(json.dumps({"env_kwargs": env_kwargs}))  # (YAML reads JSON)
    for wrong in (["--vehicle", "escape_hybrid_2005"], ["--control-dt", "1"]):
        assert main(["export-policy", str(run), "--trust-policy", *wrong]) == 2
        assert "its run configuration says" in capsys.readouterr().err
    out = tmp_path / "safe"
    assert main(["export-policy", str(run), "--trust-policy", "--out", str(out)]) == 0
    meta = json.loads((out / POLICY_FILE).read_text())
    law = meta["env_kwargs"]["equivalence_law"]
    assert meta["vehicle"] == "prius_2010" and meta["control_dt_s"] == 2.0
    assert law["soc_gain"] == 30.0
    assert law["equivalence_factor"] == SHIPPED_LAWS["prius_2010"].equivalence_factor != \
        SHIPPED_LAWS["escape_hybrid_2005"].equivalence_factor
    # a run that names no vehicle trained on the default one, and says so as its own policies do
    (run / "config.yaml").write_text(json.dumps({"env_kwargs": {"action_mode": "equivalence_residual"}}))
    assert main(["export-policy", str(run), "--trust-policy", "--out", str(out)]) == 0
    assert json.loads((out / POLICY_FILE).read_text())["vehicle"] == "escape_hybrid_2005"
    # a residual run whose vehicle nothing names (a vehicle file): its law needs --vehicle
    (run / "config.yaml").write_text(json.dumps({"env_kwargs": {"action_mode": "equivalence_residual",
                                                                "vehicle": str(tmp_path / "my_car.yaml")}}))
    assert main(["export-policy", str(run), "--trust-policy", "--out", str(out)]) == 2
    assert "give --vehicle" in capsys.readouterr().err
