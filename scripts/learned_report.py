"""The table of learned policies (README, "Learned policies"): every configuration of the given
sweeps, its seeds' validation-selected policies (``RUN/best``) benchmarked on the test cycles
against the rule, ECMS and the DP.

    python scripts/learned_report.py runs/designs runs/pretrain runs/soc_reference [--per-seed]
        [--cycles ftp75,udds,hwfet,wltc,nedc,stop_and_go] [--soc-initial 0.6] [--vehicle NAME] [--json FILE]

Per configuration: the trials, their status, the wall time per trial (the run's own clock, from
``checkpoint/state.json``; for runs older than that record, from the folder's file times), the
validation score (the selection's: cycles failed, mean SOC-corrected L/100 km) as mean and min-max
over seeds, then per test cycle the % of DP as mean and min-max over the seeds' selected
policies (a cycle some run trained on is marked so: not a held-out figure), the largest
|final - initial SOC| of any seed on any cycle, and which drivability figures were flagged
against ECMS on some cycle.
Nothing here chooses: the ranking is the validation's.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from hev_agents.benchmark import run_benchmark
from hev_agents.sweep import DEFAULT_ALGO, run_wall_time_s
from hev_env.files import write_text_atomic
from hev_env.yaml_files import read_yaml_file


def _trials(sweep: Path) -> list[dict]:
    pinned = read_yaml_file(sweep / "sweep.yml", "sweep file")  # (the sweep's pinned copy; its config path is its own)
    algo = str((pinned.get("sweep") or {}).get("algo", DEFAULT_ALGO))
    rows = list(csv.DictReader(open(sweep / "results.csv")))
    keys = [k for k in rows[0] if k not in ("trial", "seed", "status", "timesteps", "validation_failed",
                                           "validation_l_per_100km", "score", "wall_time_s", "error")]
    for r in rows:
        r["configuration"] = ", ".join(f"{k.removeprefix('env_kwargs.')}={r[k]}" for k in keys if r[k] != "")
        r["run"] = sweep / "runs" / r["trial"]
        r["controller"] = f"{algo}:{r['run'] / 'best'}"  # the validation-selected policy
        protocol = r["run"] / "protocol.yaml"
        r["trained_on"] = set(read_yaml_file(protocol, "protocol")["training_cycles"]) if protocol.is_file() else set()
        r["wall_time_s"] = _wall(r)
    return rows


def _wall(row: dict) -> float | None:
    if row.get("wall_time_s"):
        return float(row["wall_time_s"])
    run = row["run"]
    wall = run_wall_time_s(run)
    if wall is not None:
        return wall
    try:  # (a run from before that record: its files' times)
        return (run / "policy.json").stat().st_mtime - (run / "config.yaml").stat().st_mtime
    except OSError:
        return None


def _spread(values) -> str:
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    return f"{np.mean(values):.1f} ({min(values):.1f}-{max(values):.1f})" if len(values) > 1 else f"{values[0]:.1f}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweeps", nargs="+", type=Path, help="hev sweep output folders")
    p.add_argument("--cycles", default="ftp75,udds,hwfet,wltc,nedc,stop_and_go")
    p.add_argument("--soc-initial", default="0.6")
    p.add_argument("--vehicle", help="the vehicle (default: the one the sweeps' runs trained on)")
    p.add_argument("--json", type=Path, help="write the benchmark rows here too")
    p.add_argument("--per-seed", action="store_true", help="a row per trial too, in the validation's order")
    args = p.parse_args(argv)
    cycles, socs = args.cycles.split(","), [float(s) for s in args.soc_initial.split(",")]
    for sweep in args.sweeps:
        if not (sweep / "results.csv").is_file() or not (sweep / "sweep.yml").is_file():
            p.error(f"{sweep}: not a finished hev sweep folder (no results.csv and sweep.yml)")
    trials = [t for sweep in args.sweeps for t in _trials(sweep) if (t["run"] / "config.yaml").is_file()]
    vehicles = {read_yaml_file(t["run"] / "config.yaml", "run configuration").get("env_kwargs", {}).get(
        "vehicle", "escape_hybrid_2005") for t in trials}
    if args.vehicle is None and len(vehicles) > 1:
        p.error(f"the sweeps trained on several vehicles ({', '.join(sorted(vehicles))}): report one at a time")
    args.vehicle = args.vehicle or vehicles.pop()
    configs: dict[str, list[dict]] = {}
    for t in trials:
        configs.setdefault(f"{t['run'].parent.parent.name} ({t['controller'].split(':')[0]}): {t['configuration']}",
                           []).append(t)
    controllers, members = ["rule", "ecms"], {}
    for name, group in configs.items():
        runs = [t for t in group if (t["run"] / "best" / "policy.json").is_file()]
        members[name] = [t["controller"] for t in runs]
        controllers += members[name]
    print(f"benchmarking {len(controllers)} controllers on {len(cycles)} cycles x {len(socs)} SOCs", file=sys.stderr)
    rows = run_benchmark(controllers, cycles, args.vehicle, soc_initials=socs,
                         progress=lambda m: print(f"  done: {m}", file=sys.stderr))
    if args.json:
        write_text_atomic(args.json, json.dumps({"rows": rows}, indent=1, default=float))
    at = {(r["controller"], r["cycle"], r["soc_initial"]): r for r in rows}
    for soc in socs:
        print(f"\n### Initial SOC {soc:.2f} ({args.vehicle}); % of DP per test cycle, mean (min-max) over seeds\n")
        seen = set().union(*(t["trained_on"] for t in trials))
        names = [f"{c} (trained on)" if c in seen else c for c in cycles]
        print("| configuration | seeds | status | wall per trial (min) | validation: failed, L/100 km | "
              + " | ".join(names) + " | max abs(final - initial SOC) | drivability flags |")
        print("|" + "---|" * (7 + len(cycles)))
        for ref in ("rule", "ecms"):
            cells = [_spread([at[(ref, c, soc)]["pct_of_dp"]]) for c in cycles]
            worst = max(abs(at[(ref, c, soc)]["delta_soc"]) for c in cycles)
            print(f"| {ref} | - | - | - | - | " + " | ".join(cells) + f" | {worst:.3f} | - |")
        for name, group in configs.items():
            status = ", ".join(sorted({t["status"] for t in group}))
            wall = [t["wall_time_s"] / 60 for t in group if t["wall_time_s"] is not None]
            fails = [float(t["validation_failed"]) for t in group if t["validation_failed"] != ""]
            fuel = [float(t["validation_l_per_100km"]) for t in group if t["validation_l_per_100km"] != ""]
            val = "-"
            if fuel:
                val = f"{np.mean(fails):.1f}, {np.mean(fuel):.3f} ({min(fuel):.3f}-{max(fuel):.3f})"
            cells, worst, flagged = [], 0.0, set()
            for c in cycles:
                mine = [at[(m, c, soc)] for m in members[name]]
                cells.append(_spread([r["pct_of_dp"] for r in mine]))
                worst = max([worst] + [abs(r["delta_soc"]) for r in mine])
                flagged |= {f.split(" ")[0] for r in mine if r["drivability_vs_ecms"]
                            for f in r["drivability_vs_ecms"].split(", ")}
            print(f"| {name} | {len(group)} | {status} | {_spread(wall)} | {val} | " + " | ".join(cells)
                  + f" | {worst:.3f} | {', '.join(sorted(flagged)) or '-'} |")
        if args.per_seed:
            _per_seed(configs, members, at, cycles, soc)
    ranked = sorted((t for t in trials if t["validation_l_per_100km"] != ""),
                    key=lambda t: (float(t["validation_failed"]), float(t["validation_l_per_100km"])))
    if ranked:
        t = ranked[0]
        print(f"\nthe validation's choice over every trial: {t['run']} (seed {t['seed']}, {t['configuration']}; "
              f"{float(t['validation_failed']):.0f} failed, {float(t['validation_l_per_100km']):.3f} L/100 km)")
    return 0


def _per_seed(configs, members, at, cycles, soc) -> None:
    print("\n| configuration | seed | validation: failed, L/100 km | " + " | ".join(cycles)
          + " | max abs(final - initial SOC) |")
    print("|" + "---|" * (4 + len(cycles)))
    for name, group in configs.items():
        scored = [t for t in group if t["controller"] in members[name]]
        for t in sorted(scored, key=lambda t: (float(t["validation_failed"]), float(t["validation_l_per_100km"]))):
            mine = [at[(t["controller"], c, soc)] for c in cycles]
            print(f"| {name} | {t['seed']} | {float(t['validation_failed']):.0f}, {float(t['validation_l_per_100km']):.3f} | "
                  + " | ".join(_spread([r["pct_of_dp"]]) for r in mine) + f" | {max(abs(r['delta_soc']) for r in mine):.3f} |")


if __name__ == "__main__":
    sys.exit(main())
