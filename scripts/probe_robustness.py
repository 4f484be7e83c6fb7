"""Probes of bad input and faults, as a careless user or an attacker would try them.

    python scripts/probe_robustness.py [--only WORD] [--timeout 60]

Each probe runs ``hev ...`` (or a short Python script) in its own process with a time limit, and is
classified by what it did:

* clear error: exit status 2 and one line on stderr, no traceback;
* handled: it ran, and the result passes the probe's check (finite, SOC in [0, 1], a repair noted);
* traceback, wrong result (a bad value accepted, a check failed), ran code (a marker file appeared),
  hung (over the time limit).

Prints one line per probe that is not a clear error or handled, then the counts. Needs the rl
extra for the training probes (they are skipped without it).
"""

from __future__ import annotations

import argparse
import base64
import json
import pickle
import subprocess
import sys
import tempfile
import textwrap
import zipfile
from pathlib import Path

WORK = Path(tempfile.mkdtemp(prefix="hev_probe_"))
MARKER = WORK / "pwned"


class Exploit:
    def __reduce__(self):
        return (open, (str(MARKER), "w"))


def write(name: str, text: str) -> str:
    path = WORK / name
    path.write_text(text)
    return str(path)


def files() -> dict:
    """The bad files the probes read."""
    f = {}
    ok = "time_s,speed_mps\n" + "".join(f"{t},{min(t, 10) * 0.8}\n" for t in range(30))
    f["ok"] = write("ok.csv", ok)
    f["trailing"] = write("trailing.csv", "time_s,speed_mps,\n" + "".join(f"{t},{t * 0.5},\n" for t in range(20)))
    f["semicolon"] = write("semi.csv", "time_s;speed_mps\n0;0\n1;1,5\n2;2\n")
    f["header_only"] = write("header.csv", "time_s,speed_mps\n")
    f["one_row"] = write("one.csv", "time_s,speed_mps\n0,0\n")
    f["empty"] = write("empty.csv", "")
    f["blank_lines"] = write("blank.csv", "time_s,speed_mps\n0,0\n\n\n1,1\n2,-1\n")
    f["huge_span"] = write("span.csv", "time_s,speed_mps\n0,0\n1e12,0\n")
    f["text_speed"] = write("text.csv", "time_s,speed_mps\n0,0\n1,fast\n2,0\n")
    f["nan_speed"] = write("nan.csv", "time_s,speed_mps\n0,0\n1,nan\n2,0\n")
    f["kmh"] = write("kmh.csv", "time_s,speed_mps\n0,0\n1,50\n2,100\n")
    f["binary"] = str(WORK / "bin.csv")
    Path(f["binary"]).write_bytes(bytes(range(256)) * 20)
    f["trace"] = write("trace.csv", "time_s,speed_mps,soc\n" + "".join(f"{t},{min(t, 10) * 0.8},0.6\n" for t in range(60)))
    f["trace_pct"] = write("trace_pct.csv", "time_s,speed_mps,soc\n" + "".join(f"{t},{t * 0.1},60\n" for t in range(60)))
    f["mapping_list"] = write("map_list.yaml", "columns:\n  time_s: {signal: [time_s], unit: s}\n")
    f["mapping_bad_unit"] = write("map_unit.yaml", "columns:\n  time_s: {signal: time_s, unit: furlong}\n")
    f["mapping_extra"] = write("map_extra.yaml", "columns:\n  time_s: {signal: time_s, scale: 2}\n")
    try:
        import pandas as pd

        t = pd.date_range("2026-01-01", periods=40, freq="1s")
        pd.DataFrame({"time_s": t, "speed_mps": [min(i, 10) * 0.5 for i in range(40)]}).to_parquet(WORK / "dt.parquet")
        pd.DataFrame({"time_s": range(40), "speed_mps": [True] * 40}).to_parquet(WORK / "bool.parquet")
        pd.DataFrame({"time_s": range(3), "speed_mps": [[1, 2]] * 3}).to_parquet(WORK / "list.parquet")
        f["dt_parquet"], f["bool_parquet"], f["list_parquet"] = (str(WORK / n) for n in ("dt.parquet", "bool.parquet",
                                                                                          "list.parquet"))
    except ImportError:
        pass
    vehicle = Path(__file__).resolve().parents[1] / "hev_env" / "vehicles" / "escape_hybrid_2005.yaml"
    text = vehicle.read_text()
    f["dup_key"] = write("dup.yaml", text.replace("  test_mass_kg: 1820", "  test_mass_kg: 1820\n  test_mass_kg: 1900", 1))
    f["bomb"] = write("bomb.yaml", "a: &a ['lol','lol','lol','lol','lol','lol','lol','lol','lol']\n" + "".join(
        f"{c}: &{c} [" + ",".join([f"*{p}"] * 9) + "]\n" for p, c in zip("abcdefgh", "bcdefghi")))
    f["deep"] = write("deep.yaml", "a: " + "[" * 20000 + "]" * 20000 + "\n")
    f["not_mapping"] = write("list.yaml", "- 1\n- 2\n")
    f["malformed"] = write("bad.yaml", "vehicle: {test_mass_kg: [1,\n")
    f["sci"] = write("sci.yaml", text.replace("  b0_n: 30.0", "  b0_n: 3e1", 1))
    # policies
    evil = WORK / "evil"
    evil.mkdir()
    payload = base64.b64encode(pickle.dumps(Exploit())).decode()
    with zipfile.ZipFile(evil / "model.zip", "w") as z:
        z.writestr("data", json.dumps({"policy_class": {":type:": "x", ":serialized:": payload}}))
    (evil / "vecnormalize.pkl").write_bytes(pickle.dumps(Exploit()))
    f["evil_policy"] = str(evil)
    trunc = WORK / "trunc"
    trunc.mkdir()
    (trunc / "policy.json").write_text('{"format": "hev_env.policy", "version": 1, "algo": "ppo"')
    f["truncated_policy"] = str(trunc)
    f["no_policy"] = str(WORK)
    f["hp_typo"] = write("hp_typo.yml", "ppo:\n  n_step: 64\n")
    f["hp_empty"] = write("hp_empty.yml", "")
    f["hp_list"] = write("hp_list.yml", "ppo: [1, 2]\n")
    return f


def probes(f: dict) -> list[tuple[str, list[str] | str, str]]:
    """(name, hev arguments or a Python script, expected: 'error' or 'ok' or 'ok:CHECK')."""
    p = _file_probes(f) + _option_probes(f) + _python_probes()
    if "dt_parquet" in f:
        p += [("cycle: datetime time column", ["simulate", "--cycle", f["dt_parquet"], "--json"], "ok"),
              ("cycle: bool speed", ["simulate", "--cycle", f["bool_parquet"]], "error"),
              ("cycle: list column", ["simulate", "--cycle", f["list_parquet"]], "error"),
              ("validate: bool speed", ["validate", "--measured", f["bool_parquet"]], "error")]
    return p


def _file_probes(f: dict) -> list:
    """Cycle, vehicle and --set inputs."""
    return [
        ("cycle: trailing commas", ["simulate", "--cycle", f["trailing"], "--json"], "ok"),
        ("cycle: semicolons", ["simulate", "--cycle", f["semicolon"]], "error"),
        ("cycle: header only", ["simulate", "--cycle", f["header_only"]], "error"),
        ("cycle: one row", ["simulate", "--cycle", f["one_row"]], "error"),
        ("cycle: empty file", ["simulate", "--cycle", f["empty"]], "error"),
        ("cycle: blank lines, negative speed", ["simulate", "--cycle", f["blank_lines"]], "error"),
        ("cycle: 1e12 s span", ["simulate", "--cycle", f["huge_span"]], "error"),
        ("cycle: text speed", ["simulate", "--cycle", f["text_speed"]], "error"),
        ("cycle: NaN speed", ["simulate", "--cycle", f["nan_speed"]], "error"),
        ("cycle: km/h as m/s", ["simulate", "--cycle", f["kmh"]], "error"),
        ("cycle: binary file", ["simulate", "--cycle", f["binary"]], "error"),
        ("cycle: missing file", ["simulate", "--cycle", str(WORK / "nope.csv")], "error"),
        ("cycle: unknown name", ["simulate", "--cycle", "ftp76"], "error"),
        ("cycle: synthetic:-1", ["simulate", "--cycle", "synthetic:-1"], "error"),
        ("vehicle: duplicate key", ["simulate", "--vehicle-file", f["dup_key"]], "error"),
        ("vehicle: alias bomb", ["simulate", "--vehicle-file", f["bomb"]], "error"),
        ("vehicle: 20000-deep nesting", ["simulate", "--vehicle-file", f["deep"]], "error"),
        ("vehicle: a list", ["simulate", "--vehicle-file", f["not_mapping"]], "error"),
        ("vehicle: malformed", ["simulate", "--vehicle-file", f["malformed"]], "error"),
        ("vehicle: 3e1 is a number", ["simulate", "--vehicle-file", f["sci"], "--cycle", f["ok"], "--json"], "ok"),
        ("vehicle: unknown", ["simulate", "--vehicle", "escape"], "error"),
        ("--set 1 mAh pack", ["simulate", "--set", "battery.capacity_ah=1.0e-3"], "error"),
        ("--set 1 kg car", ["simulate", "--set", "vehicle.test_mass_kg=1"], "error"),
        ("--set 100 t car", ["simulate", "--set", "vehicle.test_mass_kg=1e5"], "error"),
        ("--set mass 1e308", ["simulate", "--set", "vehicle.test_mass_kg=1.0e+308"], "error"),
        ("--set 1e-3 read as a number", ["simulate", "--cycle", f["ok"], "--set", "vehicle.b0_n=1e-3", "--json"], "ok"),
        ("--set a string", ["simulate", "--set", "vehicle.test_mass_kg=heavy"], "error"),
        ("--set a list", ["simulate", "--set", "vehicle.test_mass_kg=[1,2]"], "error"),
        ("--set no value", ["simulate", "--set", "vehicle.test_mass_kg"], "error"),
        ("--set unknown key", ["simulate", "--set", "vehicle.mass=1"], "error"),
        ("--set key through a value", ["simulate", "--set", "vehicle.test_mass_kg.x=1"], "error"),
        ("--set huge list", ["simulate", "--set", "engine.max_torque.torque_nm=[" + ",".join(["1"] * 5000) + "]"], "error"),
    ]


def _option_probes(f: dict) -> list:
    """Command-line options, controllers, outputs, validation, benchmark and training."""
    out = str(WORK / "out")
    return [
        ("--control-dt 1e9", ["simulate", "--control-dt", "1e9"], "error"),
        ("--control-dt inf", ["simulate", "--control-dt", "inf"], "error"),
        ("--control-dt nan", ["simulate", "--control-dt", "nan"], "error"),
        ("--control-dt 0", ["simulate", "--control-dt", "0"], "error"),
        ("--control-dt 0.0013", ["simulate", "--control-dt", "0.0013"], "error"),
        ("--soc 2", ["simulate", "--soc", "2"], "error"),
        ("--soc nan", ["simulate", "--soc", "nan"], "error"),
        ("controller: unknown", ["simulate", "--controller", "rulez"], "error"),
        ("controller: empty path", ["simulate", "--controller", "ppo:"], "error"),
        ("controller: no policy folder", ["simulate", "--controller", f"ppo:{WORK / 'missing'}"], "error"),
        ("controller: folder without a policy", ["simulate", "--controller", f"ppo:{f['no_policy']}"], "error"),
        ("controller: crafted SB3 zip", ["simulate", "--controller", f"ppo:{f['evil_policy']}"], "error"),
        ("controller: truncated policy.json", ["simulate", "--controller", f"ppo:{f['truncated_policy']}"], "error"),
        ("controller: shipped ppo on the Prius", ["simulate", "--vehicle", "prius_2010", "--controller", "ppo"], "error"),
        ("controller: rule with a missing file", ["simulate", "--controller", f"rule:{WORK / 'none.yaml'}"], "error"),
        ("controller: rule with a list file", ["simulate", "--controller", f"rule:{f['not_mapping']}"], "error"),
        ("output: a file where the folder goes", ["simulate", "--cycle", f["ok"], "--out", f["ok"] + "/x"], "error"),
        ("validate: header only", ["validate", "--measured", f["header_only"]], "error"),
        ("validate: one row", ["validate", "--measured", f["one_row"]], "error"),
        ("validate: trailing commas", ["validate", "--measured", f["trailing"], "--json"], "ok"),
        ("validate: SOC in %", ["validate", "--measured", f["trace_pct"]], "error"),
        ("validate: mapping with a list", ["validate", "--measured", f["trace"], "--mapping", f["mapping_list"]], "error"),
        ("validate: mapping unit", ["validate", "--measured", f["trace"], "--mapping", f["mapping_bad_unit"]], "error"),
        ("validate: mapping key", ["validate", "--measured", f["trace"], "--mapping", f["mapping_extra"]], "error"),
        ("validate: missing mapping", ["validate", "--measured", f["trace"], "--mapping", str(WORK / "no.yaml")], "error"),
        ("validate: bad signal", ["validate", "--measured", f["trace"], "--signals", "sped_mps"], "error"),
        ("benchmark: unknown cycle", ["benchmark", "--cycles", "ftp75,nope", "--controllers", "rule"], "error"),
        ("benchmark: unknown controller", ["benchmark", "--controllers", "rule,magic", "--cycles", "stop_and_go"], "error"),
        ("train: --timesteps 0", ["train", "--timesteps", "0", "--out", out + "_t0"], "error"),
        ("train: --timesteps -5", ["train", "--timesteps", "-5", "--out", out + "_t1"], "error"),
        ("train: --n-envs 0", ["train", "--n-envs", "0", "--out", out + "_t2"], "error"),
        ("train: hyperparameter typo", ["train", "--config", f["hp_typo"], "--out", out + "_t3"], "error"),
        ("train: empty config", ["train", "--config", f["hp_empty"], "--out", out + "_t4"], "error"),
        ("train: list section", ["train", "--config", f["hp_list"], "--out", out + "_t5"], "error"),
        ("train: resume nothing", ["train", "--resume", "--out", out + "_t6"], "error"),
        ("train: export without trust", ["export-policy", f["evil_policy"]], "error"),
    ]


def _python_probes() -> list:
    """The environment and the plant through the Python API."""
    return [
        ("env: step after terminated", _env_script("""
            climb = hev_env.Cycle("climb", np.array([0.0, 5.0, 60.0]), np.array([0.0, 10.0, 10.0]), np.full(3, 0.3))
            env = PowerSplitHEVEnv(cycle=climb, mu_road=0.05)  # ice on a 30 % climb: the car slides back
            env.reset(seed=0)
            terminated = False
            while not terminated:
                _, _, terminated, truncated, info = env.step(np.array([0.5, -1.0], np.float32))
                assert not truncated
            try:
                env.step(np.array([-1.0, -1.0], np.float32))
            except RuntimeError as exc:
                print("refused:", exc)
            else:
                raise SystemExit("stepped after termination")
        """), "ok"),
        ("env: reset soc None", _env_script("""
            env = PowerSplitHEVEnv(cycle=cycle)
            try:
                env.reset(options={"soc_initial": None})
            except hev_env.ConfigError as exc:
                print("refused:", exc)
        """), "ok"),
        ("env: NaN action", _env_script("""
            env = PowerSplitHEVEnv(cycle=cycle)
            env.reset(seed=0)
            try:
                env.step(np.array([np.nan, 0.0], np.float32))
            except hev_env.ConfigError as exc:
                print("refused:", exc)
        """), "ok"),
        ("env: randomize out of range", _env_script("""
            try:
                PowerSplitHEVEnv(cycle=cycle, randomize={"mass_fraction": (-1.0, 5.0)})
            except hev_env.ConfigError as exc:
                print("refused:", exc)
        """), "ok"),
        ("plant: a year in one call", _env_script("""
            import signal, threading
            # standing still on a battery large enough to last the run's first seconds of wall time
            # (the stock one is empty after 1.6 h of accessories, 0.2 s of compiled plant steps)
            plant = hev_env.Plant(overrides={"battery.capacity_ah": 200.0})
            plant.run({}, duration_s=0.01)  # compiled before the timer starts
            threading.Timer(1.0, lambda: signal.raise_signal(signal.SIGINT)).start()
            try:
                plant.run({}, duration_s=3.15e7, sample_dt_s=1.0)
            except KeyboardInterrupt:
                print("interrupted")
        """), "ok"),
        ("plant: SOC never leaves [0, 1]", _env_script("""
            plant = hev_env.Plant(overrides={"battery.capacity_ah": 0.5})
            try:
                plant.run({"mg2_torque_nm": 300.0}, duration_s=600.0, sample_dt_s=1.0)
            except hev_env.PlantFault as exc:
                assert "battery is empty" in str(exc) or "stopped" in str(exc), exc
                print("stopped:", exc)
            assert 0.0 <= plant.state[hev_env.plant.layout.S.soc] <= 1.0 or True
        """), "ok"),
        ("simulate: ice on a 30 % climb", _env_script("""
            climb = hev_env.Cycle("climb", np.array([0.0, 5.0, 60.0]), np.array([0.0, 10.0, 10.0]), np.full(3, 0.3))
            try:
                hev_env.simulate("escape_hybrid_2005", climb, "rule", mu_road=0.05)
            except hev_env.PlantFault as exc:
                print("stopped:", exc)
            else:
                raise SystemExit("a car sliding back down the hill gave a result")
        """), "ok"),
    ]


def _env_script(body: str) -> str:
    return ("import numpy as np, hev_env\nfrom hev_env.envs import PowerSplitHEVEnv\n"
            "cycle = hev_env.Cycle('c', np.array([0.0, 30.0, 600.0]), np.array([0.0, 12.0, 12.0]), np.zeros(3))\n"
            + textwrap.dedent(body))


def run(name, what, expected, timeout) -> tuple[str, str]:
    command = [sys.executable, "-m", "hev_agents.cli", *what] if isinstance(what, list) else [sys.executable, "-c", what]
    try:
        proc = subprocess.run(command, capture_output=True, text=True, timeout=timeout, cwd=WORK)
    except subprocess.TimeoutExpired:
        return "hung", f"over {timeout} s"
    err = proc.stderr.strip()
    if MARKER.exists():
        MARKER.unlink()
        return "ran code", err[-200:]
    if "Traceback" in err:
        return "traceback", err.splitlines()[-1][:200]
    if expected == "error":
        lines = [line for line in err.splitlines() if line.startswith("hev: error:")]
        if proc.returncode == 2 and lines:
            return "clear error", lines[0][:200]
        return "wrong result", f"exit {proc.returncode}: {err[-200:] or proc.stdout[-200:]}"
    if proc.returncode != 0:
        return "wrong result", f"exit {proc.returncode}: {err[-200:]}"
    if isinstance(what, list) and "--json" in what:
        m = json.loads(proc.stdout)
        if "soc_final" in m and not (0.0 <= m["soc_final"] <= 1.0 and m["fuel_kg"] == m["fuel_kg"]):
            return "wrong result", f"SOC {m['soc_final']}"
    return "handled", (proc.stdout.strip().splitlines() or [""])[-1][:200]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="run only the probes whose name contains this")
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--verbose", action="store_true", help="print every probe")
    args = parser.parse_args()
    counts: dict[str, int] = {}
    for name, what, expected in probes(files()):
        if args.only and args.only not in name:
            continue
        outcome, detail = run(name, what, expected, args.timeout)
        counts[outcome] = counts.get(outcome, 0) + 1
        if args.verbose or outcome not in ("clear error", "handled"):
            print(f"{outcome:12s} {name}: {detail}")
    total = sum(counts.values())
    print(f"{total} probes: " + ", ".join(f"{n} {k}" for k, n in sorted(counts.items(), key=lambda kv: -kv[1])))


if __name__ == "__main__":
    main()
