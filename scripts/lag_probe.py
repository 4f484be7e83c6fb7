"""A trained policy of an equivalence design driven with its factor lagged by other amounts than
it was trained with (``factor_time_constant_s``): how much a slower factor would change its fuel,
before training with that lag.

    python scripts/lag_probe.py [--policy FOLDER] [--lags 0,10,30,100] [--cycles ftp75,udds]
        [--validation synthetic:1001,...,synthetic:1006]

The default policy is the Escape's shipped one. Per lag: the % of the DP on each cycle (the
benchmark's yardstick, DP solved to the run's final SOC) and the validation score the training
selection gives (``training.selection_score``: cycles failed, mean SOC-corrected L/100 km; a run
that fails here counts as failed with no fuel, where training keeps its partial fuel). The policy
did not train with these lags, so this is a probe, not a result.
"""

from __future__ import annotations

import argparse

import numpy as np

import hev_env

from hev_agents.benchmark import dp_fuel_to, dp_solutions, pct_of_dp
from hev_agents.dp import DynamicProgramming
from hev_agents.learned import LearnedController, shipped_policy_folder
from hev_agents.training import selection_score
from hev_env.errors import HevError


def _drive(policy: str, vehicle, cycle, lag_s: float) -> dict:
    controller = LearnedController(policy)
    controller._design({**controller.design_kwargs, "factor_time_constant_s": lag_s}, policy)
    return hev_env.simulate(vehicle, cycle, controller).metrics


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default=str(shipped_policy_folder()))
    parser.add_argument("--lags", default="0,10,30,100")
    parser.add_argument("--cycles", default="ftp75,udds")
    parser.add_argument("--validation", default=",".join(f"synthetic:{s}" for s in range(1001, 1007)))
    args = parser.parse_args()
    probe = LearnedController(args.policy)
    from hev_env.envs.actions import CHOOSER_MODES

    if probe.design_kwargs["action_mode"] not in CHOOSER_MODES:
        raise SystemExit(f"{args.policy}: a {probe.design_kwargs['action_mode']} policy has no factor to lag")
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
            pct = pct_of_dp(fuel, m)
            pct = "-" if pct is None else f"{pct:.1f}"
            cells.append(f"{pct}, {m['soc_final'] - m['soc_initial']:+.3f}")
        results = {}
        for name in args.validation.split(","):
            try:
                m = _drive(args.policy, vehicle, name, lag)
                results[name] = {"terminated": False, "delta_soc": m["soc_final"] - m["soc_initial"],
                                 "soc_corrected_l_per_100km": m["soc_corrected_l_per_100km"]}
            except HevError:  # the run failed (a fault no protection could save)
                results[name] = {"terminated": True, "delta_soc": np.nan, "soc_corrected_l_per_100km": np.nan}
        failed, fuel = selection_score(results)
        print(f"| {lag:g} | " + " | ".join(cells) + f" | {failed}, {fuel:.3f} |", flush=True)


if __name__ == "__main__":
    main()
