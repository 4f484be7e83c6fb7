"""The hev command line: output forms, files, and one-line errors with status 2."""

import json
import re
import subprocess
import sys

import pandas as pd
import pytest

import hev_env
from hev_agents.cli import main


def test_json_is_one_object(capsys):
    assert main(["simulate", "--cycle", "stop_and_go", "--json"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out)
    assert data["vehicle"] == "escape_hybrid_2005" and data["cycle"] == "stop_and_go" and data["controller"] == "rule"
    assert {"mpg", "soc_corrected_mpg", "fuel_kg", "mode_fractions", "engine_starts"} <= set(data)
    assert out.count("\n") == 1


def test_out_writes_trace_metrics_and_figure(tmp_path, capsys):
    assert main(["simulate", "--cycle", "stop_and_go", "--out", str(tmp_path), "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    trace = pd.read_csv(tmp_path / "trace.csv")
    assert len(trace) == 153 and "speed_mps" in trace
    assert json.loads((tmp_path / "metrics.json").read_text())["cycle"] == "stop_and_go"
    assert (tmp_path / "run.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))


def test_summary_and_cycles_list(capsys):
    assert main(["simulate", "--cycle", "stop_and_go", "--set", "vehicle.test_mass_kg=1900"]) == 0
    out = capsys.readouterr().out
    assert "mpg SOC-corrected" in out
    count, noun = re.search(r"of the time, (\d+) (starts?)\n", out).groups()
    assert (count == "1") == (noun == "start"), out  # "1 start", "3 starts"
    assert "np.float64" not in out
    assert main(["cycles"]) == 0
    assert "ftp75" in capsys.readouterr().out


@pytest.mark.parametrize("argv, words", [
    (["simulate", "--vehicle", "escape_hybird"], ["unknown vehicle", "escape_hybrid_2005"]),
    (["simulate", "--cycle", "ftp57"], ["unknown cycle", "ftp75"]),
    (["simulate", "--controller", "rul"], ["unknown controller", "'rule'"]),
    (["simulate", "--set", "vehicle.test_mass_kgg=3"], ["test_mass_kg"]),
    (["simulate", "--set", "vehicle.test_mass_kg=-3"], ["test_mass_kg", "-3", ">= 300", "plausible"]),
    (["simulate", "--set", "oops"], ["KEY=VALUE"]),
    (["simulate", "--soc", "1.5"], ["soc"]),
    (["simulate", "--cycle", "missing.csv"], ["no such cycle file"]),
    (["simulate", "--bogus"], ["unrecognized arguments"]),
])
def test_bad_input_is_one_line_and_status_2(argv, words, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    last = err[-1]
    assert last.startswith("hev: error:")
    for word in words:
        assert word in last, last
    assert "Traceback" not in "\n".join(err)


def test_malformed_files(tmp_path, capsys):
    bad_yaml = tmp_path / "car.yaml"
    bad_yaml.write_text("vehicle: {test_mass_kg: [1,\n")
    assert main(["simulate", "--vehicle-file", str(bad_yaml)]) == 2
    assert "malformed YAML" in capsys.readouterr().err
    bad_csv = tmp_path / "c.csv"
    bad_csv.write_text("time_s,speed_mps\n0,0\n1,abc\n")
    assert main(["simulate", "--cycle", str(bad_csv)]) == 2
    assert "c.csv" in capsys.readouterr().err


def test_the_installed_command_runs():
    out = subprocess.run([sys.executable, "-m", "hev_agents.cli", "cycles", "--json"], capture_output=True, text=True, check=True)
    assert {c["name"] for c in json.loads(out.stdout)["cycles"]} >= {"udds", "hwfet", "ftp75"}


def test_the_first_compile_is_announced_on_stderr(monkeypatch, capsys):
    from hev_env.plant import _jit

    monkeypatch.setattr(_jit, "compiles_first", lambda: True)
    assert main(["simulate", "--cycle", "stop_and_go", "--json"]) == 0
    assert "compiling the plant, once" in capsys.readouterr().err
    assert main(["simulate", "--cycle", "stop_and_go", "--quiet"]) == 0
    assert "compiling" not in capsys.readouterr().err


def test_compiles_first_looks_for_cached_code(tmp_path, monkeypatch):
    from hev_env.plant import _jit

    monkeypatch.setattr(_jit, "CACHE_FOLDER", tmp_path)
    monkeypatch.setattr(_jit, "CACHE", True)
    assert _jit.compiles_first()
    (tmp_path / "plant_x").mkdir()
    (tmp_path / "plant_x" / "core.plant_step-1.py311.nbi").write_bytes(b"")
    assert not _jit.compiles_first()


@pytest.mark.parametrize("argv", [
    ["simulate"], ["validate", "--measured", "m.csv"], ["benchmark"], ["train"],
])
def test_every_command_that_compiles_announces_it(argv, monkeypatch, capsys):
    from hev_agents.cli import _say_if_compiling, build_parser
    from hev_env.plant import _jit

    monkeypatch.setattr(_jit, "compiles_first", lambda: True)
    _say_if_compiling(build_parser().parse_args(argv))
    assert "compiling the plant" in capsys.readouterr().err
    _say_if_compiling(build_parser().parse_args([*argv, "--quiet"] if argv[0] != "validate" else
                                                [*argv, "--simulated", "s.csv"]))  # quiet, or nothing to compile
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(_jit, "compiles_first", lambda: False)
    _say_if_compiling(build_parser().parse_args(argv))
    assert capsys.readouterr().err == ""


def _help(argv, capsys) -> str:
    with pytest.raises(SystemExit) as info:
        main([*argv, "--help"])
    assert info.value.code == 0
    return " ".join(capsys.readouterr().out.split())  # argparse's line wrapping undone


def test_help_texts(capsys):
    train = _help(["train"], capsys)
    assert "--algo {ppo,sac,td3,rllib-ppo} the algorithm" in train and "--env-runners ENV_RUNNERS rllib-ppo" in train
    assert "--vec-env {batched,subproc} batched (the default)" in train
    assert "--seed SEED seed of the run" in train and "--quiet no progress bar or summary" in train
    assert "--vehicle VEHICLE the vehicle to train on" in train and "--cycle CYCLE train on this one cycle" in train
    for command in ("simulate", "validate"):
        assert "ppo:PATH, sac:PATH, td3:PATH" in _help([command], capsys)
    assert "ppo:PATH, sac:PATH, td3:PATH" in _help(["benchmark"], capsys)
    validate = _help(["validate"], capsys)
    assert "without it the vehicle is simulated driving the measured speed (or --cycle) --vehicle" in validate


def test_version_is_the_installed_distributions(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out == f"hev_env {version('hev_env')}\n"
    assert version("hev_env") == hev_env.__version__  # one source (pyproject reads the package's)


def test_make_vehicle_maps_has_usage():
    from pathlib import Path

    script = Path(__file__).resolve().parent.parent / "scripts" / "make_vehicle_maps.py"
    done = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.startswith("usage:") and "prius_2010" in done.stdout
    bad = subprocess.run([sys.executable, str(script), "escape_hybrid"], capture_output=True, text=True)
    assert bad.returncode == 2 and "invalid choice: 'escape_hybrid'" in bad.stderr and "Traceback" not in bad.stderr


def _run_folder(folder, steps: int, eval_freq: int, eval_cycles, evaluated, pretrained: bool = False):
    folder.mkdir()
    (folder / "config.yaml").write_text(json.dumps({"algo": "ppo", "total_timesteps": steps, "eval_freq": eval_freq,
                                                    "eval_cycles": eval_cycles, "validation_cycles": []}))
    (folder / "checkpoint").mkdir()
    (folder / "checkpoint" / "state.json").write_text(json.dumps({"num_timesteps": steps, "n_updates": 1}))
    if pretrained:
        (folder / "pretrain.yaml").write_text("episodes: 1\n")
    if evaluated:
        points = ([0] if pretrained else []) + list(range(eval_freq, steps, eval_freq)) + [steps]
        (folder / "eval.csv").write_text("timesteps,cycle\n" + "".join(f"{n},hwfet\n" for n in points))
    return folder


@pytest.mark.parametrize("steps, freq, cycles, evaluated, words", [
    (128, 50000, ["hwfet"], True, ["eval.csv", "at 128 steps;", "128 steps are fewer than eval_freq 50000"]),
    (60000, 50000, ["hwfet"], True, ["eval.csv", "at 50000, 60000 steps)"]),
    (300000, 50000, ["hwfet"], True, ["at 50000, 100000, ..., 300000 steps)"]),
    (128, 50000, ["hwfet"], "pretrained", ["at 0, 128 steps; 0 is the policy cloned from the DP", "fewer than eval_freq"]),
    (0, 50000, ["hwfet"], True, ["at 0 steps;", "fewer than eval_freq"]),  # (no pretraining: step 0 is no clone)
    (128, 50000, ["hwfet"], False, ["no evaluation", "eval.csv is missing"]),
    (128, 50000, [], False, ["no evaluation", "no eval_cycles or validation_cycles"]),
])
def test_the_train_summary_says_what_was_evaluated(tmp_path, steps, freq, cycles, evaluated, words):
    from hev_agents.cli import _evaluation_note

    note = _evaluation_note(_run_folder(tmp_path / "run", steps, freq, cycles, bool(evaluated),
                                        pretrained=evaluated == "pretrained"))
    assert all(w in note for w in words), note
    assert ("eval.csv (" in note) == bool(evaluated)
    assert ("cloned from the DP" in note) == (evaluated == "pretrained")
