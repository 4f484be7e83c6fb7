"""Benchmark of supervisory controllers: fuel economy per controller, cycle and initial SOC,
against the dynamic-programming optimum.

``pct_of_dp`` compares each run with the DP on its own terms: the fuel the DP needs to drive the
same cycle from the same SOC to the same final SOC, over the fuel the controller burnt, in
percent (100: the optimum). The DP is solved to that final SOC (starting from the corrections
its charge-sustaining solve measured in the plant; for a run ending more than
``FAR_FROM_INITIAL_SOC`` from its initial SOC, also from none, and the best replay counts), and
its replay's small miss of the target is priced at the DP's own marginal value of SOC. A
comparison of SOC-corrected figures would instead price the SOC difference at the SOC
correction's fixed rate, which a controller that charges
while the engine runs anyway (a cold engine held on) beats: on a short cycle that alone was worth
3 %. ``pct_of_dp`` is None when the DP cannot end where the run did (off its SOC grid).

A row is ``charge_sustaining`` when the battery's net energy change is within 1 % of the fuel
energy (SAE J1711's criterion for reporting a hybrid's fuel economy without correction); the
SOC-corrected figures of other rows depend on the correction's rate and are flagged.

A controller given as ``ALGO:PATTERN`` with a wildcard (``ppo:runs/long/runs/*``) is every
trained run that matches, one row with the mean and the spread (min, max) over them. Cycles and
initial SOCs run in parallel processes when there are cores for them.
"""

from __future__ import annotations

import csv
import dataclasses
import glob
import io
import math
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from typing import Callable

import numpy as np

from hev_env import DEFAULT_VEHICLE, Vehicle, load_cycle, load_vehicle, simulate
from hev_env.control import accounting, make_controller
from hev_env.control.drivability import DRIVABILITY_KEYS
from hev_env.errors import ConfigError

from .distributed import share_cores
from .dp import DynamicProgramming, DPSolution, load_dp_config, solve

ROW_KEYS = ("controller", "cycle", "vehicle", "soc_initial", "soc_corrected_l_per_100km", "soc_corrected_mpg",
            "epa_weighted_mpg", "fuel_l_per_100km", "mpg", "delta_soc", "charge_sustaining",
            "battery_energy_share", "engine_on_fraction", "engine_starts", "battery_power_mean_abs_kw", "pct_of_dp",
            "dp_fuel_kg", "runs", "soc_corrected_mpg_min", "soc_corrected_mpg_max", "pct_of_dp_min", "pct_of_dp_max",
            *DRIVABILITY_KEYS, "drivability_vs_ecms", "wall_time_s")
CHARGE_SUSTAINING_SHARE = 0.01  # SAE J1711: |net battery energy| within 1 % of the fuel energy
DP_TARGET_MISS = 0.005  # a DP replay further than this from the run's final SOC gives no pct_of_dp
FAR_FROM_INITIAL_SOC = 0.02  # a run ending further than this from its initial SOC gets a second DP solve, from scratch
WILDCARDS = "*?["
ABOVE_DP_MARGIN = 1e-6  # percent: rounding, not a better controller (any row above 100 % is flagged)
CYCLES_PER_PANEL = 6  # benchmark.png: at most this many cycles side by side
DP_TOLERANCE_PCT = 0.3  # the DP's stated optimality: no controller scores above 100 + this
# a row is flagged for drivability where it is this much worse than ECMS on the same cycle and SOC
# (EST: margins above the run-to-run spread of the shipped controllers, so that a flag means a
# policy that buys fuel with starts or torque holes, not noise)
WORSE_THAN_ECMS = {  # key: (factor, offset): flagged above factor * ECMS's + offset
    "engine_starts": (1.5, 2.0),
    "start_torque_dip_max_frac": (1.0, 0.05),
    "wheel_torque_error_rms_frac": (1.5, 0.005),
    "jerk_rms_mps3": (1.25, 0.0),
}


def expand_controllers(specs) -> dict[str, list[str]]:
    """Each spec and the controllers it stands for: itself, or for ``ALGO:PATTERN`` with a
    wildcard every matching run folder (sorted); a pattern that matches nothing is an error."""
    out = {}
    for spec in specs:
        algo, sep, pattern = spec.partition(":")
        if sep and any(ch in pattern for ch in WILDCARDS):
            runs = sorted(p for p in glob.glob(pattern) if os.path.isdir(p))
            if not runs:
                raise ConfigError(f"controller {spec!r}: no run folder matches {pattern!r}")
            out[spec] = [f"{algo}:{p}" for p in runs]
        else:
            out[spec] = [spec]
    return out


BACKENDS = ("local", "ray")


def run_benchmark(controllers, cycles, vehicle: Vehicle | str = DEFAULT_VEHICLE, overrides=None,
                  soc_initials=(0.6,), controller_options=None, workers: int | None = None,
                  progress: Callable[[str], None] | None = None, backend: str = "local",
                  address: str | None = None) -> list[dict]:
    """A row per controller, cycle and initial SOC (see ROW_KEYS). The jobs (cycles x SOCs) run
    with ``backend="local"`` in ``workers`` processes (default: one per core, at most one per
    job), or with ``"ray"`` as Ray tasks (``agents/distributed.py``: a local instance, ``address``
    or ``RAY_ADDRESS``); the rows are the same. ``controller_options`` reach the trained
    policies' controllers (``trust_policy``); ``progress(message)`` after each job."""
    if backend not in BACKENDS:
        raise ConfigError(f"backend {backend!r} is not allowed: expected one of {', '.join(BACKENDS)}")
    vehicle = vehicle if isinstance(vehicle, Vehicle) else load_vehicle(vehicle, overrides)
    groups = expand_controllers(controllers)
    cycles, soc_initials = list(cycles), [float(soc) for soc in soc_initials]
    asked = [(cycle, soc) for cycle in cycles for soc in soc_initials]
    # the longest cycles first, so that the last job a worker takes is a short one (a job's DP
    # solves grow with the cycle's length); the rows keep the order asked for
    length_s = [_length_s(cycle) for cycle in cycles]
    order = sorted(range(len(asked)), key=lambda i: -length_s[i // len(soc_initials)])
    jobs = [asked[i] for i in order]
    workers = min(workers or os.cpu_count() or 1, len(jobs))
    args = [(vehicle, cycle, soc, groups, controller_options or {}) for cycle, soc in jobs]
    results = []
    if backend == "ray":
        from .distributed import ray_map

        def done(i):
            if progress:
                progress(f"{jobs[i][0]} from SOC {jobs[i][1]:g}")

        results = ray_map(_job, args, address, done)
    elif workers > 1:
        # forkserver: a worker forked from this process would inherit its OpenMP threads, which do
        # not survive a fork (hev_env.plant._jit.jit_parallel); the workers share the cores
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("forkserver"),
                                   initializer=share_cores, initargs=(max(1, (os.cpu_count() or 1) // workers),))
        try:
            for (cycle, soc), rows in zip(jobs, pool.map(_job, args)):
                results.append(rows)
                if progress:
                    progress(f"{cycle} from SOC {soc:g}")
        finally:  # a failed job (or Ctrl-C) does not wait for the queued ones
            pool.shutdown(wait=True, cancel_futures=True)
    else:
        for (cycle, soc), a in zip(jobs, args):
            results.append(_job(a))
            if progress:
                progress(f"{cycle} from SOC {soc:g}")
    in_order = [None] * len(asked)
    for i, rows in zip(order, results):
        in_order[i] = rows
    return [row for rows in in_order for row in rows]


def _length_s(cycle) -> float:
    """The cycle's duration [s] (0 for one this process cannot read: a file only a Ray cluster's
    nodes have, whose job says what is wrong with it if anything is)."""
    try:
        return load_cycle(cycle).duration_s
    except (ConfigError, OSError):
        return 0.0


def _job(args) -> list[dict]:
    """Every controller on one cycle from one SOC, and the DP for each run's final SOC."""
    vehicle, cycle_name, soc0, groups, options = args
    cycle = load_cycle(cycle_name)
    dp = DynamicProgramming()
    runs = {"dp": simulate(vehicle, cycle, dp, soc_initial=soc0).metrics}
    base = dp.solution
    for members in [*groups.values(), ["ecms"]]:  # (ECMS: the drivability reference)
        for name in members:
            if name not in runs:
                ctrl = make_controller(name, **(options if ":" in name else {}))
                runs[name] = simulate(vehicle, cycle, ctrl, soc_initial=soc0).metrics
    rows = []
    for spec, members in groups.items():
        member_rows = [_row(vehicle, cycle, name, runs[name],
                            runs[name]["fuel_kg"] if name == "dp" else dp_fuel_for_run(vehicle, cycle, base, runs[name]))
                       for name in members]
        rows.append(_aggregate(spec, member_rows))
    for row in rows:
        row["drivability_vs_ecms"] = "" if row["controller"] == "ecms" else drivability_vs(row, runs["ecms"])
    return rows


def drivability_vs(row: dict, ecms: dict) -> str:
    """What in ``row`` is worse than ECMS's run (``ecms``) beyond ``WORSE_THAN_ECMS``'s margins."""
    worse = []
    for key, (factor, offset) in WORSE_THAN_ECMS.items():
        if row[key] > factor * ecms[key] + offset:
            shown = (lambda v: f"{v:.0f}") if key == "engine_starts" else \
                (lambda v: f"{v:.2f}") if key == "jerk_rms_mps3" else (lambda v: f"{v:.1%}")
            worse.append(f"{key} {shown(row[key])} (ECMS {shown(ecms[key])})")
    return ", ".join(worse)


def dp_solutions(vehicle, cycle, base: DPSolution, target: float) -> list[DPSolution]:
    """The DP solved to ``target`` from the same SOC, control step and temperatures as ``base``
    (the charge-sustaining solve): from ``base``'s corrections and, for a target more than
    ``FAR_FROM_INITIAL_SOC`` from the initial SOC, from none as well, through all of the
    configuration's iterations on a SOC grid twice as fine (the corrections were measured on the
    charge-sustaining path, and a path that charges or drains far from it can price the other way;
    each iteration is one more replay in the plant to choose the best from: ``scripts/dp_report.py
    --parts far``; on a short cold cycle drained by 0.09, halving the SOC step found 2.6 % less
    fuel: docs/model.md §14.1)."""
    if abs(target - base.replay.soc[-1]) <= 1e-4:
        return [base]
    dt, engine_c, ambient_c = base.run
    solutions = [solve(vehicle, cycle, dt, base.soc_initial, soc_final=target, start_from=base)]
    if abs(target - base.soc_initial) > FAR_FROM_INITIAL_SOC:
        grid = load_dp_config()
        every = dataclasses.replace(grid, min_iterations=grid.max_iterations, soc_step=grid.soc_step / 2)
        solutions.append(solve(vehicle, cycle, dt, base.soc_initial, every, soc_final=target, engine_temp_c=engine_c,
                               ambient_temp_c=ambient_c))
    return solutions


def dp_fuel_to(solutions: list[DPSolution], target: float) -> float | None:
    """The best of the solutions' replays priced to ``target`` (None: none ends within
    ``DP_TARGET_MISS`` of it)."""
    reached = [sol.fuel_to(target) for sol in solutions if abs(target - sol.replay.soc[-1]) <= DP_TARGET_MISS]
    return min(reached) if reached else None


def dp_fuel_for_run(vehicle, cycle, base: DPSolution, m: dict) -> float | None:
    """The DP's fuel [kg] from the run's initial to its final SOC (None: beyond the DP's reach)."""
    return dp_fuel_to(dp_solutions(vehicle, cycle, base, m["soc_final"]), m["soc_final"])


def pct_of_dp(dp_fuel_kg: float | None, m: dict) -> float | None:
    """A run's score: the DP's fuel to the run's final SOC over the run's fuel, in % (None: no DP
    figure, or a run that burnt nothing)."""
    return None if dp_fuel_kg is None or m["fuel_kg"] <= 0 else 100.0 * dp_fuel_kg / m["fuel_kg"]


def _row(vehicle, cycle, name: str, m: dict, dp_fuel_kg: float | None) -> dict:
    fuel_j = m["fuel_kg"] * accounting.fuel_lhv_j_per_kg(vehicle)
    share = m["battery_energy_used_kj"] * 1e3 / fuel_j if fuel_j > 0 else math.inf
    pct = pct_of_dp(dp_fuel_kg, m)
    return {
        "controller": name, "cycle": cycle.name, "vehicle": vehicle.name, "soc_initial": m["soc_initial"],
        "soc_corrected_l_per_100km": m["soc_corrected_l_per_100km"], "soc_corrected_mpg": m["soc_corrected_mpg"],
        "epa_weighted_mpg": m.get("epa_weighted_mpg"),  # the FTP-75's bag weighting (None elsewhere)
        "fuel_l_per_100km": m["fuel_l_per_100km"], "mpg": m["mpg"], "delta_soc": m["soc_final"] - m["soc_initial"],
        "charge_sustaining": bool(abs(share) <= CHARGE_SUSTAINING_SHARE), "battery_energy_share": share,
        "engine_on_fraction": m["engine_on_fraction"], "engine_starts": m["engine_starts"],
        "battery_power_mean_abs_kw": m["battery_power_mean_abs_kw"], "pct_of_dp": pct, "dp_fuel_kg": dp_fuel_kg,
        **{key: m[key] for key in DRIVABILITY_KEYS}, "wall_time_s": m["wall_time_s"],
    }


def _aggregate(spec: str, rows: list[dict]) -> dict:
    """One row for a controller's runs: the mean of each figure, the min and max of the headline
    ones, charge-sustaining only if every run was."""
    def mean(key):
        values = [r[key] for r in rows]
        if any(v is None for v in values):
            return None
        return values[0] if isinstance(values[0], str) else float(np.mean(values))

    out = {key: mean(key) for key in rows[0] if key not in ("controller", "charge_sustaining")}
    out.update(controller=spec, cycle=rows[0]["cycle"], vehicle=rows[0]["vehicle"], runs=len(rows),
               charge_sustaining=all(r["charge_sustaining"] for r in rows),
               engine_starts=out["engine_starts"] if len(rows) > 1 else rows[0]["engine_starts"])
    for key in ("soc_corrected_mpg", "pct_of_dp"):
        values = [r[key] for r in rows if r[key] is not None]
        out[f"{key}_min"] = min(values) if values else None
        out[f"{key}_max"] = max(values) if values else None
    return out


def above_dp(row: dict) -> bool:
    """The row scores above the DP (beyond rounding)."""
    return row["pct_of_dp"] is not None and row["pct_of_dp"] > 100.0 + ABOVE_DP_MARGIN


def flags(row: dict) -> str:
    """What a reader must know about a row: not charge-sustaining, above the DP, no DP figure,
    drivability worse than ECMS's."""
    notes = []
    if not row["charge_sustaining"]:
        notes.append("not charge-sustaining")
    if row["pct_of_dp"] is None:
        notes.append("no DP for its final SOC")
    elif above_dp(row):
        notes.append("ABOVE THE DP")
    if row.get("drivability_vs_ecms"):
        notes.append(f"drivability worse than ECMS: {row['drivability_vs_ecms']}")
    return "; ".join(notes)


def _fmt(value, spec: str, missing: str = "-") -> str:
    return missing if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, spec)


def markdown(rows) -> str:
    lines = ["| controller | cycle | SOC0 | SOC-corr. L/100 km | SOC-corr. mpg | EPA-weighted mpg | raw mpg "
             "| final - initial SOC | charge-sust. | % of DP | engine on | starts | mean abs battery kW "
             "| jerk RMS (m/s^3) | torque error RMS | start/stop dip | battery limit excess | wall (s) | notes |",
             "|" + "---|" * 19]
    for r in rows:
        mpg = _fmt(r["soc_corrected_mpg"], ".2f")
        pct = _fmt(r["pct_of_dp"], ".1f")
        if r["runs"] > 1:
            mpg += f" ({_fmt(r['soc_corrected_mpg_min'], '.2f')}-{_fmt(r['soc_corrected_mpg_max'], '.2f')}, {r['runs']} runs)"
            pct += f" ({_fmt(r['pct_of_dp_min'], '.1f')}-{_fmt(r['pct_of_dp_max'], '.1f')})"
        lines.append(f"| {r['controller']} | {r['cycle']} | {r['soc_initial']:.2f} | {r['soc_corrected_l_per_100km']:.3f} "
                     f"| {mpg} | {_fmt(r['epa_weighted_mpg'], '.2f')} | {r['mpg']:.2f} | {r['delta_soc']:+.3f} "
                     f"| {'yes' if r['charge_sustaining'] else 'NO'} | {pct} | {r['engine_on_fraction']:.0%} "
                     f"| {r['engine_starts']:.0f} | {r['battery_power_mean_abs_kw']:.2f} "
                     f"| {r['jerk_rms_mps3']:.2f} | {r['wheel_torque_error_rms_frac']:.1%} "
                     f"| {r['start_torque_dip_max_frac']:.1%} | {r['battery_limit_excess_max_frac']:.2%} "
                     f"| {r['wall_time_s']:.2f} | {flags(r)} |")
    return "\n".join(lines)


def to_csv(rows) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=ROW_KEYS)
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def bar_chart(rows, path) -> None:
    """% of DP per cycle and controller, on an axis that resolves 1 %, each bar labelled with its
    percentage and SOC-corrected mpg (a panel per initial SOC, and per part of at most
    ``CYCLES_PER_PANEL`` cycles)."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch
    from matplotlib.ticker import MultipleLocator

    all_cycles = list(dict.fromkeys(r["cycle"] for r in rows))
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    socs = list(dict.fromkeys(r["soc_initial"] for r in rows))
    pcts = [r["pct_of_dp"] for r in rows if r["pct_of_dp"] is not None]
    low = math.floor(min(pcts, default=90.0)) - 2.0
    # many cycles wrap onto more panels, so that the labels stay readable
    per_panel = math.ceil(len(all_cycles) / math.ceil(len(all_cycles) / CYCLES_PER_PANEL))
    chunks = [all_cycles[i:i + per_panel] for i in range(0, len(all_cycles), per_panel)]
    panels = [(soc, chunk, n) for soc in socs for n, chunk in enumerate(chunks)]
    fig = Figure(figsize=(max(8.0, 1.6 * per_panel * max(len(controllers), 2) / 2), 4.5 * len(panels)),
                 constrained_layout=True)
    axes = np.atleast_1d(fig.subplots(len(panels), 1))
    width = 0.8 / len(controllers)
    for ax, (soc, cycles, part) in zip(axes, panels):
        for i, c in enumerate(controllers):
            for j, cy in enumerate(cycles):
                r = next((r for r in rows if r["cycle"] == cy and r["controller"] == c and r["soc_initial"] == soc), None)
                if r is None or r["pct_of_dp"] is None:
                    continue
                x = j + i * width
                ax.bar(x, r["pct_of_dp"] - low, width, bottom=low, color=f"C{i}",
                       hatch=None if r["charge_sustaining"] else "//", edgecolor="black", linewidth=0.4)
                ax.text(x, r["pct_of_dp"] + 0.15, f"{r['pct_of_dp']:.1f}%\n{r['soc_corrected_mpg']:.1f} mpg",
                        ha="center", va="bottom", fontsize=7)
        ax.set_xticks(np.arange(len(cycles)) + width * (len(controllers) - 1) / 2, cycles)
        ax.set_ylim(low, 103.5)
        ax.yaxis.set_major_locator(MultipleLocator(1.0 if 103.5 - low <= 17 else 2.0))
        ax.grid(axis="y", linewidth=0.4, alpha=0.6)
        ax.axhline(100.0, color="black", linewidth=0.8)
        ax.set_ylabel("% of the DP optimum (fuel, same final SOC)")
        of = f", part {part + 1} of {len(chunks)}" if len(chunks) > 1 else ""
        ax.set_title(f"{rows[0]['vehicle']}, initial SOC {soc:.2f}{of} (hatched: not charge-sustaining)")
        # the legend's own patches: a controller's colour plain, the hatch once for what it means
        handles = [Patch(facecolor=f"C{i}", edgecolor="black", linewidth=0.4, label=c) for i, c in enumerate(controllers)]
        handles.append(Patch(facecolor="white", edgecolor="black", hatch="//", linewidth=0.4, label="not charge-sustaining"))
        ax.legend(handles=handles, loc="upper right", fontsize=8, ncols=len(handles))
    fig.savefig(path, dpi=100, format="png")
