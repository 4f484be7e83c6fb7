"""The table of learned policies (README, "Learned policies"): every configuration of the given
sweeps, its seeds' validation-selected policies (``RUN/best``) benchmarked on the test cycles
against the rule, ECMS and the DP.

    python scripts/learned_report.py runs/designs runs/pretrain runs/soc_reference
        [--cycles ftp75,udds,hwfet,wltc,nedc,stop_and_go] [--soc-initial 0.6] [--vehicle escape_hybrid_2005]
        [--json FILE]

Per configuration: the trials, their status, the wall time per trial (the run's own clock, from
``checkpoint/state.json``; for runs older than that record, from the folder's file times), the
validation score (the selection's: cycles failed, mean SOC-corrected L/100 km) as mean and min-max
over seeds, then per test cycle the % of DP as mean and min-max over the seeds' selected
policies, and whether every seed's run was charge-sustaining and free of drivability flags.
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
from hev_env.files import write_text_atomic


def _trials(sweep: Path) -> list[dict]:
    rows = list(csv.DictReader(open(sweep / "results.csv")))
    keys = [k for k in rows[0] if k not in ("trial", "seed", "status", "timesteps", "validation_failed",
                                           "validation_l_per_100km", "score", "wall_time_s", "error")]
    for r in rows:
        r["configuration"] = ", ".join(f"{k.removeprefix('env_kwargs.')}={r[k]}" for k in keys if r[k] != "")
        r["run"] = sweep / "runs" / r["trial"]
        r["wall_time_s"] = _wall(r)
    return rows


def _wall(row: dict) -> float | None:
    if row.get("wall_time_s"):
        return float(row["wall_time_s"])
    run = row["run"]
    try:
        state = json.loads((run / "checkpoint" / "state.json").read_text())
        if "wall_time_s" in state:
            return float(state["wall_time_s"])
        return (run / "policy.json").stat().st_mtime - (run / "config.yaml").stat().st_mtime
    except (OSError, ValueError):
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
    p.add_argument("--vehicle", default="escape_hybrid_2005")
    p.add_argument("--json", type=Path, help="write the benchmark rows here too")
    args = p.parse_args(argv)
    cycles, socs = args.cycles.split(","), [float(s) for s in args.soc_initial.split(",")]
    trials = [t for sweep in args.sweeps for t in _trials(sweep)]
    configs: dict[str, list[dict]] = {}
    for t in trials:
        configs.setdefault(f"{t['run'].parent.parent.name}: {t['configuration']}", []).append(t)
    controllers, members = ["rule", "ecms"], {}
    for name, group in configs.items():
        runs = [t for t in group if (t["run"] / "best" / "policy.json").is_file()]
        members[name] = [f"ppo:{t['run'] / 'best'}" for t in runs]
        controllers += members[name]
    print(f"benchmarking {len(controllers)} controllers on {len(cycles)} cycles x {len(socs)} SOCs", file=sys.stderr)
    rows = run_benchmark(controllers, cycles, args.vehicle, soc_initials=socs,
                         progress=lambda m: print(f"  done: {m}", file=sys.stderr))
    if args.json:
        write_text_atomic(args.json, json.dumps({"rows": rows}, indent=1, default=float))
    at = {(r["controller"], r["cycle"], r["soc_initial"]): r for r in rows}
    for soc in socs:
        print(f"\n### Initial SOC {soc:.2f} ({args.vehicle}); % of DP per test cycle, mean (min-max) over seeds\n")
        print("| configuration | seeds | status | wall per trial (min) | validation: failed, L/100 km | "
              + " | ".join(cycles) + " | all charge-sustaining | drivability flags |")
        print("|" + "---|" * (6 + len(cycles)))
        for ref in ("rule", "ecms"):
            cells = [_spread([at[(ref, c, soc)]["pct_of_dp"]]) for c in cycles]
            cs = all(at[(ref, c, soc)]["charge_sustaining"] for c in cycles)
            print(f"| {ref} | - | - | - | - | " + " | ".join(cells) + f" | {'yes' if cs else 'no'} | - |")
        for name, group in configs.items():
            status = ", ".join(sorted({t["status"] for t in group}))
            wall = [t["wall_time_s"] / 60 for t in group if t["wall_time_s"] is not None]
            fails = [float(t["validation_failed"]) for t in group if t["validation_failed"] != ""]
            fuel = [float(t["validation_l_per_100km"]) for t in group if t["validation_l_per_100km"] != ""]
            val = "-"
            if fuel:
                val = f"{np.mean(fails):.1f}, {np.mean(fuel):.3f} ({min(fuel):.3f}-{max(fuel):.3f})"
            cells, cs, flagged = [], True, set()
            for c in cycles:
                mine = [at[(m, c, soc)] for m in members[name]]
                cells.append(_spread([r["pct_of_dp"] for r in mine]))
                cs &= all(r["charge_sustaining"] for r in mine)
                flagged |= {r["drivability_vs_ecms"].split(" ")[0] for r in mine if r["drivability_vs_ecms"]}
            print(f"| {name} | {len(group)} | {status} | {_spread(wall)} | {val} | " + " | ".join(cells)
                  + f" | {'yes' if cs and members[name] else 'no'} | {', '.join(sorted(flagged)) or '-'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
