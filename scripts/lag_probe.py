"""A trained policy of a chooser design driven with its factor lagged after training: how much
of its fuel a slower factor would save, before training with the lag (``factor_time_constant_s``).

    python scripts/lag_probe.py [--policy agents/policies/ppo_escape_hybrid_2005] [--lags 0,10,30,100]
        [--cycles ftp75,udds] [--validation synthetic:1001,...,synthetic:1006]

Per lag: the % of the DP on each cycle (the benchmark's yardstick, DP solved to the run's final
SOC) and the validation score the training selection would give (cycles failed, mean SOC-corrected
L/100 km). The policy never saw the lag, so this is a probe, not a result.
"""

from __future__ import annotations

import argparse

import numpy as np

import hev_env

from hev_agents.benchmark import dp_fuel_to, dp_solutions
from hev_agents.dp import DynamicProgramming
from hev_agents.learned import LearnedController
from hev_agents.training import CHARGE_SUSTAINING_SOC


def _drive(policy: str, vehicle, cycle, lag_s: float) -> dict:
    controller = LearnedController(policy)
    controller._lag_s = lag_s  # (read at reset, as a policy trained with the lag records it)
    return hev_env.simulate(vehicle, cycle, controller).metrics


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default="agents/policies/ppo_escape_hybrid_2005")
    parser.add_argument("--lags", default="0,10,30,100")
    parser.add_argument("--cycles", default="ftp75,udds")
    parser.add_argument("--validation", default=",".join(f"synthetic:{s}" for s in range(1001, 1007)))
    args = parser.parse_args()
    probe = LearnedController(args.policy)
    vehicle = hev_env.load_vehicle(probe.policy.meta.get("vehicle") or hev_env.DEFAULT_VEHICLE)
    lags = [float(x) for x in args.lags.split(",")]
    bases = {}
    for name in args.cycles.split(","):
        cycle = hev_env.load_cycle(name)
        dp = DynamicProgramming()
        hev_env.simulate(vehicle, cycle, dp)
        bases[name] = (cycle, dp.solution)
    print(f"{args.policy} on {vehicle.name}\n")
    print("| lag (s) | " + " | ".join(f"{c}: % of DP, final - initial SOC" for c in bases) + " | validation: failed, L/100 km |")
    print("|---|" + "---|" * (len(bases) + 1))
    for lag in lags:
        cells = []
        for name, (cycle, base) in bases.items():
            m = _drive(args.policy, vehicle, cycle, lag)
            fuel = dp_fuel_to(dp_solutions(vehicle, cycle, base, m["soc_final"]), m["soc_final"])
            pct = "-" if fuel is None else f"{100.0 * fuel / m['fuel_kg']:.1f}"
            cells.append(f"{pct}, {m['soc_final'] - m['soc_initial']:+.3f}")
        runs = [_drive(args.policy, vehicle, c, lag) for c in args.validation.split(",")]
        failed = sum(abs(m["soc_final"] - m["soc_initial"]) > CHARGE_SUSTAINING_SOC for m in runs)
        fuel = np.mean([m["soc_corrected_l_per_100km"] for m in runs])
        print(f"| {lag:g} | " + " | ".join(cells) + f" | {failed}, {fuel:.3f} |", flush=True)


if __name__ == "__main__":
    main()
