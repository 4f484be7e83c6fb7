"""The DP yardstick's evidence: plan against replay on every cycle, the grid study, the engine
temperature's effect (its warm-up state and its stage cost), and the solve time.

    python scripts/dp_report.py [--vehicle escape_hybrid_2005] [--cycles ...] [--study ftp75,udds]
                                [--parts agreement,grid,temperature,timing,far,far_grid] [--far stop_and_go]
                                [--far-soc 0.7] [--far-controllers ecms,ppo]

Every figure is the policy's replay in the full plant, except the "planned" columns (the plan on
the corrected quasi-static stages). Tables print as markdown.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import hev_env
from hev_env.cycles import cycle_names
from hev_env.errors import ConfigError

from hev_agents.dp import AGREEMENT_FUEL, AGREEMENT_SOC, load_dp_config, solve

RANDOM_CYCLES = ("synthetic:1", "synthetic:2", "synthetic:3")
PARTS = ("agreement", "grid", "temperature", "timing", "far", "far_grid")
DEFAULT_PARTS = PARTS[:5]  # (far_grid only when asked: minutes a cycle)
FAR_FACTORS = (2.0, 2.5, 3.0, 3.5)  # constant equivalence factors: from draining to charging hard
FAR_SOCS = (0.5, 0.6, 0.7)


def agreement(vehicle, cycles, grid) -> None:
    """Plan against replay of the chosen policy on each cycle, against the yardstick's agreement
    target (``dp.AGREEMENT_FUEL``, ``AGREEMENT_SOC``)."""
    print("\n### Plan and replay\n")
    print("| cycle | iterations (chosen) | planned fuel (g) | replay fuel (g) | fuel gap | planned SOC end | replay SOC end | SOC gap | solve + replays (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    worst_fuel = worst_soc = 0.0
    for name in cycles:
        try:
            sol = solve(vehicle, hev_env.load_cycle(name), grid=grid)
        except ConfigError as exc:  # e.g. the full-pedal run, which no vehicle follows to the letter
            print(f"| {name} | {exc} |||||||")
            continue
        it = sol.chosen
        worst_fuel, worst_soc = max(worst_fuel, abs(it.fuel_gap)), max(worst_soc, abs(it.soc_gap))
        print(f"| {name} | {len(sol.iterations)} ({sol.chosen_index + 1}) | {it.planned_fuel_kg * 1e3:.1f} | {it.replay_fuel_kg * 1e3:.1f} "
              f"| {it.fuel_gap * 100:+.2f} % | {it.planned_soc_final:.4f} | {it.replay_soc_final:.4f} "
              f"| {it.soc_gap:+.4f} | {sol.solve_time_s:.2f} |", flush=True)
    print(f"\nworst: fuel {worst_fuel * 100:.2f} % (target {AGREEMENT_FUEL * 100:g} %), SOC {worst_soc:.4f} "
          f"(target {AGREEMENT_SOC:g})")


def _replay_fuel_g(vehicle, cycle, grid, **kwargs) -> tuple[float, float, float]:
    """The replay's fuel [g], its final SOC, and its fuel priced to the initial SOC [g] (the DP's
    own marginal value of SOC: less for a replay that ended above it), so that runs a little off
    the target compare."""
    sol = solve(vehicle, cycle, grid=grid, **kwargs)
    return sol.replay.total_fuel_kg * 1e3, float(sol.replay.soc[-1]), sol.fuel_to(sol.soc_initial) * 1e3


def grid_study(vehicle, cycles, grid) -> None:
    """Halve the SOC step and double the engine power levels: the replayed optimum's change."""
    print("\n### Grid: halving each step\n")
    variants = (("shipped", {}), ("SOC step / 2", {"soc_step": grid.soc_step / 2}),
                ("power levels x 2", {"power_levels": grid.power_levels * 2}),
                ("both", {"soc_step": grid.soc_step / 2, "power_levels": grid.power_levels * 2}))
    print("| cycle | grid | SOC step | power levels | replay fuel (g) | replay SOC end | SOC-corrected (g) | change |")
    print("|---|---|---|---|---|---|---|---|")
    for name in cycles:
        cycle = hev_env.load_cycle(name)
        base = None
        for label, change in variants:
            g = dataclasses.replace(grid, **change)
            fuel, soc, corrected = _replay_fuel_g(vehicle, cycle, g)
            base = corrected if base is None else base
            print(f"| {name} | {label} | {g.soc_step:g} | {g.power_levels} | {fuel:.1f} | {soc:.4f} | {corrected:.1f} "
                  f"| {(corrected / base - 1) * 100:+.2f} % |", flush=True)


def temperature_study(vehicle, cycles, grid) -> None:
    """What the engine's temperature is worth, from a cold start: the optimum with the warm-up
    phase's temperature state (points ``warm_up_temp_step_k`` apart) against one with half the
    step (the grid study), one without the state (the engine at the temperature per step, and the
    hold where, its last replay measured), and one that plans with a warm engine (the replays'
    corrections still see the cold engine)."""
    print("\n### Engine temperature: the warm-up state and the stage cost\n")
    finer = grid.warm_up_temp_step_k / 2
    print(f"| cycle | warm-up state, {grid.warm_up_temp_step_k:g} K step (g, SOC-corrected) | {finer:g} K step | change "
          "| without the state | change | planned warm | change |")
    print("|---|---|---|---|---|---|---|---|")
    for name in cycles:
        cycle = hev_env.load_cycle(name)
        if cycle.warm_start:
            continue
        base = _replay_fuel_g(vehicle, cycle, grid)[2]
        others = [_replay_fuel_g(vehicle, cycle, dataclasses.replace(grid, warm_up_temp_step_k=finer))[2],
                  _replay_fuel_g(vehicle, cycle, dataclasses.replace(grid, warm_up_temp_step_k=0.0))[2],
                  _replay_fuel_g(vehicle, cycle, grid, plan_engine_warm=True)[2]]
        print(f"| {name} | {base:.1f} | " + " | ".join(f"{g:.1f} | {(g / base - 1) * 100:+.2f} %" for g in others) + " |",
              flush=True)


def timing(vehicle, cycles, grid, repeats: int = 3) -> None:
    """Wall time of a whole solve (all iterations, replays included), median of ``repeats``."""
    print(f"\n### Solve time (median of {repeats}, after one warm-up run for the compiler)\n")
    print("| cycle | iterations | solve + replays (s) | per backward pass (s) | per replay (s) |")
    print("|---|---|---|---|---|")
    for name in cycles:
        cycle = hev_env.load_cycle(name)
        solve(vehicle, cycle, grid=grid)
        walls, sols = [], []
        for _ in range(repeats):
            start = time.perf_counter()
            sols.append(solve(vehicle, cycle, grid=grid))
            walls.append(time.perf_counter() - start)
        sol = sols[-1]
        print(f"| {name} | {len(sol.iterations)} | {statistics.median(walls):.2f} "
              f"| {statistics.median(i.solve_time_s for i in sol.iterations if i.solved):.3f} "
              f"| {statistics.median(i.replay_time_s for i in sol.iterations):.3f} |", flush=True)


def far_study(vehicle, cycles) -> None:
    """Runs that end far from their initial SOC, scored as the benchmark scores them: ECMS with a
    constant equivalence factor (no SOC feedback) from several SOCs, cold and warm, against the
    DP solved to each run's final SOC from the charge-sustaining solve's corrections alone and
    with the second solve from none that the benchmark adds for such runs (``pct_of_dp``)."""
    from hev_agents.benchmark import FAR_FROM_INITIAL_SOC, dp_fuel_to, dp_solutions, pct_of_dp
    from hev_agents.dp import DynamicProgramming
    from hev_agents.ecms import ECMS, load_ecms_config

    print("\n### Runs that end far from their initial SOC (ECMS at a constant equivalence factor)\n")
    print("| cycle | engine start | initial SOC | factor | final - initial SOC | % of DP, corrections of the charge-sustaining solve "
          "| % of DP (the benchmark's) |")
    print("|---|---|---|---|---|---|---|")
    shipped = load_ecms_config(vehicle=vehicle.name)
    worst = {}
    for name in cycles:
        cycle = hev_env.load_cycle(name)
        for engine_c in (None, 90.0):
            start = "warm" if engine_c is not None or cycle.warm_start else "cold"
            for soc0 in FAR_SOCS:
                dp = DynamicProgramming()
                hev_env.simulate(vehicle, cycle, dp, soc_initial=soc0, engine_temp_c=engine_c)
                base = dp.solution
                for factor in FAR_FACTORS:
                    config = dataclasses.replace(shipped, equivalence_factor=factor, soc_gain=0.0, soc_integral_gain=0.0)
                    m = hev_env.simulate(vehicle, cycle, ECMS(config), soc_initial=soc0, engine_temp_c=engine_c).metrics
                    far = abs(m["soc_final"] - soc0) > FAR_FROM_INITIAL_SOC
                    solutions = dp_solutions(vehicle, cycle, base, m["soc_final"])
                    fuel = [dp_fuel_to(solutions[:1], m["soc_final"]), dp_fuel_to(solutions, m["soc_final"])]
                    pct = [pct_of_dp(f, m) for f in fuel]
                    if far and pct[1] is not None:
                        worst[start] = max(worst.get(start, 0.0), pct[1])
                    shown = ["-" if p is None else f"{p:.1f}" for p in pct]
                    print(f"| {name} | {start} | {soc0:.1f} | {factor:.1f} | {m['soc_final'] - soc0:+.3f} | {shown[0]} "
                          f"| {shown[1]} |", flush=True)
    print("\nhighest % of DP (the benchmark's) of a run ending beyond "
          f"{FAR_FROM_INITIAL_SOC:g} of its initial SOC: " + ", ".join(f"{k} {v:.1f} %" for k, v in sorted(worst.items())))


def far_grid_study(vehicle, cycles, socs, controllers) -> None:
    """Runs of the shipped controllers that end far from their initial SOC, scored as the
    benchmark scores them (the better of ``benchmark.dp_solutions``' two: from the
    charge-sustaining solve's corrections, and the second solve, from none, every iteration, the
    SOC step halved) and by the second solve on each grid of 48 or twice as many engine powers and
    a SOC step halved or not: how much the yardstick for such a run depends on its grid. The last
    column is the best replay of any iteration of the benchmark's two solves, its plan confirmed or
    not (the benchmark takes the best whose plan the replay confirmed, if any is)."""
    from hev_agents.benchmark import DP_TARGET_MISS, FAR_FROM_INITIAL_SOC, dp_fuel_to, dp_solutions
    from hev_agents.dp import DynamicProgramming, fuel_priced_to
    from hev_env.control import make_controller

    base_grid = load_dp_config()
    far = dataclasses.replace(base_grid, min_iterations=base_grid.max_iterations)
    grids = {f"{levels} powers, SOC step {step:g}": dataclasses.replace(far, power_levels=levels, soc_step=step)
             for levels in (base_grid.power_levels, 2 * base_grid.power_levels)
             for step in (base_grid.soc_step / 2, base_grid.soc_step)}
    shipped = next(iter(grids))  # the benchmark's own second solve: dp_solutions has it
    print("\n### Far-target runs: the second solve on other grids (% of DP)\n")
    print("| cycle | initial SOC | controller | final - initial SOC | the benchmark's | " + " | ".join(grids)
          + " | any replay of the benchmark's solves |")
    print("|---|---|---|---|---|" + "---|" * (len(grids) + 1))

    def any_replay_kg(solutions, target):
        priced = [fuel_priced_to(it.replay_fuel_kg, it.replay_soc_final, target, sol.marginal_fuel_kg_per_soc())
                  for sol in solutions for it in sol.iterations if abs(it.replay_soc_final - target) <= DP_TARGET_MISS]
        return min(priced) if priced else None

    for name in cycles:
        cycle = hev_env.load_cycle(name)
        for soc0 in socs:
            dp = DynamicProgramming()
            hev_env.simulate(vehicle, cycle, dp, soc_initial=soc0)
            base = dp.solution
            dt, engine_c, ambient_c = base.run
            for controller in controllers:
                m = hev_env.simulate(vehicle, cycle, make_controller(controller), soc_initial=soc0).metrics
                target = m["soc_final"]
                if abs(target - soc0) <= FAR_FROM_INITIAL_SOC:
                    continue
                solutions = dp_solutions(vehicle, cycle, base, target)
                shown = [dp_fuel_to(solutions, target)]
                shown += [dp_fuel_to(solutions[-1:] if label == shipped else
                                     [solve(vehicle, cycle, dt, soc0, g, soc_final=target, engine_temp_c=engine_c,
                                            ambient_temp_c=ambient_c)], target) for label, g in grids.items()]
                shown.append(any_replay_kg(solutions, target))
                cells = ["-" if f is None else f"{100 * f / m['fuel_kg']:.2f}" for f in shown]
                print(f"| {name} | {soc0:.1f} | {controller} | {target - soc0:+.3f} | " + " | ".join(cells) + " |",
                      flush=True)


def _parts(text: str) -> list[str]:
    """``--parts``: names from PARTS, comma-separated."""
    parts = [p.strip() for p in text.split(",") if p.strip()]
    unknown = [p for p in parts if p not in PARTS]
    if unknown or not parts:
        raise argparse.ArgumentTypeError(f"{', '.join(unknown) or repr(text)} is not a part: expected any of {', '.join(PARTS)}")
    return parts


def _socs(text: str) -> list[float]:
    """``--far-soc``: initial SOCs, comma-separated, each in (0, 1)."""
    try:
        socs = [float(x) for x in text.split(",")]
    except ValueError:
        socs = []
    if not socs or not all(0.0 < s < 1.0 for s in socs):
        raise argparse.ArgumentTypeError(f"{text!r}: expected initial SOCs between 0 and 1, comma-separated, e.g. 0.5,0.7")
    return socs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicle", default="escape_hybrid_2005")
    parser.add_argument("--cycles", default=",".join(tuple(cycle_names()) + RANDOM_CYCLES),
                        help="cycles of the agreement table (default: every built-in and three random ones)")
    parser.add_argument("--study", default="ftp75,udds", help="cycles of the grid, temperature and timing studies")
    parser.add_argument("--parts", default=list(DEFAULT_PARTS), type=_parts,
                        help=f"any of {', '.join(PARTS)}, comma-separated (default: all but far_grid)")
    parser.add_argument("--far", default="stop_and_go", help="cycles of the far-from-initial-SOC studies")
    parser.add_argument("--far-soc", default=[0.7], type=_socs, help="initial SOCs of the far_grid study (default 0.7)")
    parser.add_argument("--far-controllers", default="ecms,ppo", help="controllers of the far_grid study")
    args = parser.parse_args()
    try:  # (bad names are found before any part runs: one line, status 2)
        vehicle = hev_env.load_vehicle(args.vehicle)
        for name in {*args.cycles.split(","), *args.study.split(","), *args.far.split(",")}:
            hev_env.load_cycle(name)
        if "far_grid" in args.parts:
            from hev_env.control import make_controller
            for name in args.far_controllers.split(","):
                make_controller(name)
    except ConfigError as exc:
        parser.exit(2, f"dp_report.py: {exc}\n")
    grid = load_dp_config()
    parts = args.parts
    print(f"## DP report: {args.vehicle}\n\ngrid: SOC {grid.soc_min}..{grid.soc_max} step {grid.soc_step}, engine off / split / parallel; "
          f"controls EV + {grid.power_levels} engine powers x (split, parallel); start prior {grid.start_cost_g} g; "
          f"iterations {grid.min_iterations}..{grid.max_iterations} to {grid.fuel_tolerance * 100:g} % fuel "
          f"and {grid.soc_tolerance:g} SOC, then {grid.smoothing_iterations} smoothed replays (near-ties within "
          f"{grid.smoothing_g:g} g)")
    cycles, study = args.cycles.split(","), args.study.split(",")
    if "agreement" in parts:
        agreement(vehicle, cycles, grid)
    if "grid" in parts:
        grid_study(vehicle, study, grid)
    if "temperature" in parts:
        temperature_study(vehicle, study, grid)
    if "timing" in parts:
        timing(vehicle, study[:1], grid)
    if "far" in parts:
        far_study(vehicle, args.far.split(","))
    if "far_grid" in parts:
        far_grid_study(vehicle, args.far.split(","), args.far_soc, args.far_controllers.split(","))


if __name__ == "__main__":
    main()
