"""The search behind agents/ecms.yaml: ECMS's equivalence factor, SOC feedback and regeneration
reserve on training cycles, ranked by SOC-corrected fuel among the settings that end every
training cycle within ``--soc-band`` of its initial SOC.

    python scripts/tune_ecms.py [--vehicle escape_hybrid_2005] [--cycles synthetic:100..109]
        [--equivalence-factor 2.65,2.75,2.85,2.95] [--soc-gain 14,20,28] [--regen-reserve 0.4,0.5,0.6]

The training cycles are random ones (``synthetic:SEED``) that no benchmark uses; check the
winner on the built-in cycles and other seeds with ``hev benchmark --controllers ecms:FILE``.
"""

from __future__ import annotations

import argparse
import itertools
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import hev_env

from hev_agents.ecms import ECMS, load_ecms_config

KEYS = ("equivalence_factor", "soc_gain", "regen_reserve")


def _cycles(text: str) -> list[str]:
    """synthetic:100..109 or a comma-separated list."""
    if text.startswith("synthetic:") and ".." in text:
        first, last = text.removeprefix("synthetic:").split("..")
        return [f"synthetic:{seed}" for seed in range(int(first), int(last) + 1)]
    return text.split(",")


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


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicle", default="escape_hybrid_2005")
    parser.add_argument("--cycles", default="synthetic:100..109")
    parser.add_argument("--equivalence-factor", default="2.65,2.75,2.85,2.95")
    parser.add_argument("--soc-gain", default="14,20,28")
    parser.add_argument("--regen-reserve", default="0.4,0.5,0.6")
    parser.add_argument("--soc-band", type=float, default=0.015, help="largest |final - initial SOC| allowed")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    cycles = _cycles(args.cycles)
    grid = [dict(zip(KEYS, values)) for values in itertools.product(
        _floats(args.equivalence_factor), _floats(args.soc_gain), _floats(args.regen_reserve))]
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


if __name__ == "__main__":
    main()
