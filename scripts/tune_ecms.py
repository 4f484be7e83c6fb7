"""The search behind agents/ecms.yaml: ECMS's equivalence factor, SOC feedback (proportional and
integral), regeneration reserve, warm-up terms and start/stop penalties on training cycles,
ranked by SOC-corrected fuel among the settings that end every training cycle within
``--soc-band`` of its initial SOC.

    python scripts/tune_ecms.py [--vehicle escape_hybrid_2005] [--cycles synthetic:100..109,urban:100..109]
        [--equivalence-factor 2.65,2.8,2.95] [--soc-gain 20,28] [--soc-integral-gain 0.003,0.03,0.1]
        [--regen-reserve 0.5,0.6,0.7] [--warm-up-feedback 0] [--warm-up-release 150,200]
        [--start-penalty 0.1] [--stop-penalty 0.2] [--power-levels 96] [--per-cycle]
    python scripts/tune_ecms.py --hindsight --cycles ftp75,udds,hwfet,wltc,nedc [--vehicle prius_2010]

The training cycles are random ones (``synthetic:SEED``, mostly highway, and ``urban:SEED``, city
driving) that no benchmark or validation uses; check the winner on the built-in cycles and other
seeds with ``hev benchmark --controllers ecms:FILE``, or with ``--cycles`` here on other seeds
(the shipped settings were checked on 22: synthetic:1..6, the benchmark's random cycles,
urban:1..6, and synthetic:1001..1006 and urban:1001..1004, the learned policies' validation
cycles; those checks decided only whether to adopt a search's winner over the first tuning's
settings).

The shipped settings, searched before the warm-up terms existed (add ``--warm-up-feedback 1
--warm-up-release 0`` to repeat these two): the Escape's from the default grid, refined with ``--equivalence-factor
2.95,3.1,3.25 --soc-gain 24,28,34 --soc-integral-gain 0.003,0.03 --regen-reserve 0.55,0.6,0.65``
(the same winner). The Prius's search, ``--vehicle prius_2010 --equivalence-factor 2.75,2.95,3.1
--soc-gain 28,34,40 --soc-integral-gain 0.003 --regen-reserve 0.6,0.7``, ranks its first settings
(2.75, 28, 0.6) second, 0.02 % behind the winner (2.95, 28, 0.7): within that, they were kept.
The warm-up terms (``warm_up_feedback``, ``warm_up_release_s``; docs/model.md §14) came after:
``--warm-up-feedback 0,0.1,0.25,0.5,1 --warm-up-release 0`` at the Escape's settings ranks 0
first, and
``--equivalence-factor 2.8,2.95,3.1 --soc-gain 20,28,34 --soc-integral-gain 0.003
--regen-reserve 0.5,0.6,0.7 --warm-up-release 100,150,200`` keeps the Escape's s0, kp and reserve
with a release of 150 s (200 s ends a cycle 0.016 off); the Prius's ``--equivalence-factor
2.75,2.95 --soc-gain 28,34 --soc-integral-gain 0.003 --regen-reserve 0.6,0.7 --warm-up-release
0,100,150,200`` again ranks its settings 0.02 % behind (2.95, 28, 0.7), both at 200 s (250 s and
longer end a cycle beyond the band). The start/stop penalties at the Escape's settings
(``--start-penalty 0.1,0.3,0.6 --stop-penalty 0.2,0.5,1 --warm-up-release 150``) change the fuel
by at most 0.11 % among the settings within the band, and the shipped 0.1 g and 0.2 g rank first
(0.1 g and 0.5 g: 23 starts a cycle against 30, for 0.02 % more fuel).

All of these ran on 24 power levels (``--power-levels 24`` repeats them). ECMS now takes 96:
``--equivalence-factor 2.85,2.95,3.05 --soc-gain 20,28 --soc-integral-gain 0.003 --regen-reserve 0.6
--warm-up-release 150 --power-levels 24,96`` (the Prius: ``--equivalence-factor 2.65,2.75,2.85``,
``--warm-up-release 200``) still ranks the shipped settings first within the band, at 96.
"""

from __future__ import annotations

import argparse
import itertools
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import hev_env

from hev_agents.ecms import ECMS, load_ecms_config

KEYS = ("equivalence_factor", "soc_gain", "soc_integral_gain", "regen_reserve", "warm_up_feedback",
        "warm_up_release_s", "start_penalty_g", "stop_penalty_g", "power_levels")


def _cycles(text: str) -> list[str]:
    """A comma-separated list of cycles, each a name or a range of seeds (synthetic:100..109)."""
    out = []
    for item in text.split(","):
        style, _, seeds = item.partition(":")
        if ".." in seeds:
            first, last = seeds.split("..")
            out += [f"{style}:{seed}" for seed in range(int(first), int(last) + 1)]
        else:
            out.append(item)
    return out


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",")]


def _run(job) -> tuple[dict, list[tuple[float, float, float]]]:
    vehicle, cycles, setting = job
    config = load_ecms_config(overrides=setting, vehicle=vehicle)
    out = []
    for name in cycles:
        m = hev_env.simulate(vehicle, name, ECMS(config)).metrics
        out.append((m["soc_corrected_l_per_100km"], m["soc_final"] - m["soc_initial"], m["engine_starts"]))
    return setting, out


def _hindsight(job) -> tuple:
    """ECMS with a constant factor (no SOC feedback, no reserve), the factor bisected on the cycle
    itself until the run ends charge-sustaining: the best a causal ECMS could do if it knew the
    cycle's factor in advance. (cycle, factor, final - initial SOC, % of DP, the shipped law's
    % of DP, a note); a % of DP is None where the DP reaches no figure."""
    from hev_agents.benchmark import dp_fuel_for_run, pct_of_dp
    from hev_agents.dp import solve
    from hev_env.errors import ConfigError

    vehicle_name, name, lo, hi = job
    vehicle, cycle = hev_env.load_vehicle(vehicle_name), hev_env.load_cycle(name)
    try:
        base = solve(vehicle, cycle)
    except ConfigError as exc:
        return name, None, None, None, None, str(exc)

    def metrics(s0):
        config = load_ecms_config(overrides={"equivalence_factor": s0, "soc_gain": 0.0, "soc_integral_gain": 0.0,
                                             "regen_reserve": 0.0}, vehicle=vehicle_name)
        return hev_env.simulate(vehicle, cycle, ECMS(config)).metrics

    def score(m):
        return pct_of_dp(dp_fuel_for_run(vehicle, cycle, base, m), m)

    def gain(m):
        return m["soc_final"] - m["soc_initial"]

    shipped = score(hev_env.simulate(vehicle, cycle, ECMS(load_ecms_config(vehicle=vehicle_name))).metrics)
    if not gain(metrics(lo)) < 0 < gain(metrics(hi)):
        return name, None, None, None, shipped, f"no constant factor in {lo:g}-{hi:g} ends it charge-sustaining"
    for _ in range(12):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gain(metrics(mid)) < 0 else (lo, mid)
    s0, m = min(((s, metrics(s)) for s in (lo, hi)), key=lambda sm: abs(gain(sm[1])))
    return name, s0, gain(m), score(m), shipped, ""


def hindsight(vehicle: str, cycles: list[str], workers: int, band: float, bounds: tuple[float, float]) -> None:
    with ProcessPoolExecutor(workers) as pool:
        rows = list(pool.map(_hindsight, [(vehicle, c, *bounds) for c in cycles]))
    print(f"{vehicle}: ECMS with the constant factor that ends each cycle charge-sustaining, found on that cycle\n")
    print("| cycle | factor | final - initial SOC | % of DP | shipped ECMS, % of DP | note |")
    print("|---|---|---|---|---|---|")

    def shown(x, spec):
        return "-" if x is None else format(x, spec)

    for name, s0, d_soc, pct, shipped, note in rows:
        if d_soc is not None and abs(d_soc) > band:
            note = f"ends beyond the {band:g} band: the final SOC jumps with the factor"
        print(f"| {name} | {shown(s0, '.3f')} | {shown(d_soc, '+.4f')} | {shown(pct, '.2f')} | {shown(shipped, '.2f')} "
              f"| {note} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicle", default="escape_hybrid_2005")
    parser.add_argument("--cycles", default="synthetic:100..109,urban:100..109")
    parser.add_argument("--equivalence-factor", default="2.65,2.8,2.95")
    parser.add_argument("--soc-gain", default="20,28")
    parser.add_argument("--soc-integral-gain", default="0.003,0.03,0.1")
    parser.add_argument("--regen-reserve", default="0.5,0.6,0.7")
    parser.add_argument("--warm-up-feedback", default="0")
    parser.add_argument("--warm-up-release", default="150,200", help="warm_up_release_s values [s]")
    parser.add_argument("--start-penalty", default="0.1", help="start_penalty_g values [g]")
    parser.add_argument("--stop-penalty", default="0.2", help="stop_penalty_g values [g]")
    parser.add_argument("--power-levels", default=None,
                        help="power_levels values (engine power candidates; default: the shipped ecms.yaml's)")
    parser.add_argument("--soc-band", type=float, default=0.015, help="largest |final - initial SOC| allowed")
    parser.add_argument("--per-cycle", action="store_true",
                        help="also print each setting's SOC-corrected fuel and final - initial SOC per cycle")
    parser.add_argument("--hindsight", action="store_true",
                        help="instead of the search: per cycle, the constant factor that ends it charge-sustaining, "
                             "found on the cycle itself, and its %% of the DP against the shipped ECMS's")
    parser.add_argument("--hindsight-bounds", default="1.5,4.5",
                        help="the factors the bisection starts between: one that drains, one that charges")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    cycles = _cycles(args.cycles)
    if args.hindsight:
        hindsight(args.vehicle, cycles, args.workers, args.soc_band, tuple(_floats(args.hindsight_bounds)))
        return
    grid = [dict(zip(KEYS, values)) for values in itertools.product(
        _floats(args.equivalence_factor), _floats(args.soc_gain), _floats(args.soc_integral_gain),
        _floats(args.regen_reserve), _floats(args.warm_up_feedback),
        _floats(args.warm_up_release), _floats(args.start_penalty), _floats(args.stop_penalty),
        [int(x) for x in (args.power_levels or str(load_ecms_config(vehicle=args.vehicle).power_levels)).split(",")])]
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(_run, [(args.vehicle, cycles, g) for g in grid]))
    fuel = np.array([[r[0] for r in out] for _, out in results])
    ref = fuel.min(axis=0)  # the best setting on each cycle
    rows = []
    for (setting, out), f in zip(results, fuel):
        d_soc = np.array([r[1] for r in out])
        rows.append((float(np.mean(f / ref)), float(np.abs(d_soc).max()), float(np.mean([r[2] for r in out])), setting))
    rows.sort(key=lambda r: (r[1] > args.soc_band, r[0]))
    print(f"{args.vehicle} on {', '.join(cycles)}: SOC-corrected fuel relative to the best setting per cycle\n")
    print("| " + " | ".join(KEYS) + " | fuel (mean ratio) | max abs dSOC | starts (mean) | within band |")
    print("|" + "---|" * (len(KEYS) + 4))
    for mean_ratio, worst, starts, setting in rows:
        print("| " + " | ".join(f"{setting[k]:g}" for k in KEYS)
              + f" | {mean_ratio:.4f} | {worst:.3f} | {starts:.1f} | {'yes' if worst <= args.soc_band else 'no'} |")
    if args.per_cycle:
        print("\nPer cycle: SOC-corrected L/100 km (final - initial SOC)\n")
        print("| " + " | ".join(KEYS) + " | " + " | ".join(cycles) + " |")
        print("|" + "---|" * (len(KEYS) + len(cycles)))
        for setting, out in results:
            print("| " + " | ".join(f"{setting[k]:g}" for k in KEYS) + " | "
                  + " | ".join(f"{fuel:.3f} ({d_soc:+.3f})" for fuel, d_soc, _ in out) + " |")


if __name__ == "__main__":
    main()
