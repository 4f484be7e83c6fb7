"""The ``hev`` command line: ``hev simulate``, ``hev train``, ``hev benchmark``, ``hev validate``, ``hev cycles``.

This module parses arguments and prints; the work is done by library functions. Errors in what
the user gave (an unknown vehicle, cycle, controller or key, a malformed file, an out-of-range
value, an unwritable output folder) print one line to stderr and exit with status 2, without a
traceback. Any other exception is a bug, and shows its traceback.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import warnings
from pathlib import Path
from typing import Any, Callable, Sequence

from hev_env.envs.actions import ACTION_MODES
from hev_env.errors import HevError
from hev_env.files import write_atomic
from hev_env.yaml_files import load_yaml

EXIT_USAGE = 2


class UsageError(Exception):
    """A problem with what the user asked for: reported in one line, exit status 2."""


def _parse_set(items: Sequence[str]) -> dict[str, Any]:
    """``KEY=VALUE`` pairs; the value is read as YAML (numbers, lists, true/false)."""
    overrides = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise UsageError(f"--set {item!r}: expected KEY=VALUE, e.g. --set vehicle.test_mass_kg=1900")
        try:
            overrides[key.strip()] = load_yaml(value, f"--set {key.strip()}")
        except HevError:
            raise UsageError(f"--set {item!r}: the value {value!r} is not a number, list or word") from None
    return overrides


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "item"):
        return _jsonable(value.item())
    return value


def _write(path: Path, write: Callable[[Path], None]) -> None:
    """Write an output file atomically; an unwritable place is the user's to fix (status 2)."""
    try:
        write_atomic(path, write)
    except OSError as exc:
        raise UsageError(f"{path}: cannot write: {exc.strerror or exc}") from None


def _write_json(path: Path, data) -> None:
    _write(path, lambda tmp: tmp.write_text(json.dumps(_jsonable(data), indent=2)))


def _vehicle(args):
    """The vehicle of --vehicle / --vehicle-file with the --set overrides."""
    import hev_env

    return hev_env.load_vehicle(args.vehicle_file or args.vehicle or hev_env.DEFAULT_VEHICLE, _parse_set(args.set))


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _summary(result, vehicle: str, cycle: str, controller: str) -> str:
    m = result.metrics
    lines = [
        f"{vehicle} on {cycle} with {controller}: {m['distance_km']:.2f} km in {m['duration_s']:.0f} s",
        f"  fuel economy   {m['soc_corrected_mpg']:.1f} mpg SOC-corrected ({m['soc_corrected_l_per_100km']:.2f} L/100 km); "
        f"raw {m['mpg']:.1f} mpg ({m['fuel_l_per_100km']:.2f} L/100 km), {m['fuel_kg'] * 1000:.0f} g fuel",
        f"  SOC            {m['soc_initial']:.3f} -> {m['soc_final']:.3f}",
        f"  engine         on {m['engine_on_fraction']:.0%} of the time, {_plural(m['engine_starts'], 'start')}",
        "  modes          " + ", ".join(f"{k} {v:.0%}" for k, v in m["mode_fractions"].items()),
        f"  speed error    RMS {m['speed_error_rms_mps']:.3f} m/s, max {m['speed_error_max_mps']:.2f} m/s",
        f"  battery        mean |P| {m['battery_power_mean_abs_kw']:.1f} kW, RMS {m['battery_power_rms_kw']:.1f} kW",
        f"  drivability    wheel-torque error RMS {m['wheel_torque_error_rms_frac']:.1%} of mean |demand|, "
        f"start/stop dip {m['start_torque_dip_max_frac']:.0%}, jerk RMS {m['jerk_rms_mps3']:.2f} m/s^3, "
        f"battery beyond its limit by {m['battery_limit_excess_max_frac']:.2%} at most",
        f"  energy books   residual {m['energy_residual_fraction']:.1e} of throughput",
    ]
    if "time_0_60_s" in m:
        lines.append(f"  0-60 mph       {m['time_0_60_s']:.1f} s")
    overrides = {k: v for k, v in m["override_fractions"].items() if v > 0}
    if overrides:
        lines.append("  protections    " + ", ".join(f"{k} {v:.1%}" for k, v in overrides.items()))
    lines.append(f"  wall time      {m['wall_time_s']:.2f} s")
    return "\n".join(lines)


def _progress_bar(quiet: bool):
    """(progress callback, close) for a run: a bar on an interactive stderr, else nothing."""
    if quiet or not sys.stderr.isatty():
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=0, unit="s", desc="simulating", file=sys.stderr, leave=False)

    def progress(done, total):
        bar.total = total
        bar.update(done - bar.n)

    return progress, bar.close


def _controller_options(args, spec: str) -> dict:
    """--trust-policy reaches the trained-policy controllers (ALGO:PATH) only."""
    return {"trust_policy": True} if getattr(args, "trust_policy", False) and ":" in spec else {}


def _controller(args, spec: str):
    from hev_env.control import make_controller

    return make_controller(spec, **_controller_options(args, spec))


def cmd_simulate(args) -> int:
    from hev_env import simulate

    vehicle = _vehicle(args)
    controller = _controller(args, args.controller)
    progress, close = _progress_bar(args.quiet)
    try:
        result = simulate(vehicle, args.cycle, controller, control_dt_s=args.control_dt, soc_initial=args.soc,
                          sample_dt_s=args.sample_dt, progress=progress)
    finally:
        close()
    name = vehicle.name
    if args.out:
        from hev_env.plotting import plot_run

        out = Path(args.out)
        _write(out / "trace.csv", lambda p: result.trace.to_csv(p, index=False))
        _write_json(out / "metrics.json", {"vehicle": name, "cycle": result.cycle.name, "controller": args.controller,
                                           **result.metrics})
        _write(out / "run.png", lambda p: plot_run(result.trace, f"{name}, {result.cycle.name}, {args.controller}", p))
    if args.json:
        print(json.dumps(_jsonable({**result.metrics, "vehicle": name, "cycle": result.cycle.name,
                                    "controller": args.controller})))
    elif not args.quiet:
        print(_summary(result, name, result.cycle.name, args.controller))
        if args.out:
            print(f"  wrote          {Path(args.out) / 'trace.csv'}, metrics.json, run.png")
    return 0


def cmd_cycles(args) -> int:
    from hev_env.cycles import cycle_names, load_cycle

    rows = [load_cycle(name).summary() for name in cycle_names()]
    if args.json:
        print(json.dumps({"cycles": rows}))
        return 0
    print(f"{'name':<12} {'duration (s)':>12} {'distance (km)':>14} {'max speed (m/s)':>16}  description")
    for r in rows:
        print(f"{r['name']:<12} {r['duration_s']:>12.0f} {r['distance_km']:>14.3f} {r['max_speed_mps']:>16.2f}  {r['description']}")
    return 0


def cmd_validate(args) -> int:
    import hev_env
    from hev_env.validation import load_trace, plot_signal, simulate_measured, validate

    measured = load_trace(args.measured, args.mapping)
    signals = [s.strip() for s in args.signals.split(",")] if args.signals else None
    if args.simulated:
        if args.vehicle or args.vehicle_file or args.cycle:
            raise UsageError("give either --simulated FILE or --vehicle/--cycle to simulate, not both")
        simulated = load_trace(args.simulated)
    else:
        cycle = hev_env.load_cycle(args.cycle) if args.cycle else None
        simulated = simulate_measured(measured, _vehicle(args), cycle, _controller(args, args.controller))
    report = validate(measured, simulated, signals, max_delay_s=args.max_delay)
    if args.out:
        out = Path(args.out)
        _write_json(out / "validation.json", {"measured": args.measured, "simulated": simulated.source,
                                              "delay_s": report.delay_s, "rows": report.rows, "notes": report.notes})
        for row in report.rows:
            t, m, sm = report.aligned[row["signal"]]
            _write(out / f"{row['signal']}.png",
                   lambda p, r=row, t=t, m=m, sm=sm: plot_signal(r["signal"], r["unit"], t, m, sm, r, p))
    if args.json:
        print(json.dumps(_jsonable({"delay_s": report.delay_s, "rows": report.rows, "notes": report.notes})))
    else:
        print(report.markdown())
    return 0


def cmd_benchmark(args) -> int:
    import hev_env
    from hev_env.control import make_controller

    from .benchmark import ROW_KEYS, above_dp, bar_chart, expand_controllers, flags, markdown, run_benchmark, to_csv

    controllers = [c.strip() for c in args.controllers.split(",") if c.strip()]
    cycles = [c.strip() for c in args.cycles.split(",") if c.strip()]
    socs = _soc_list(args.soc_initial)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers {args.workers}: expected a whole number >= 1")
    if args.address and args.backend != "ray":
        raise UsageError("--address is for --backend ray")
    if args.backend == "ray":
        from .distributed import require_ray

        require_ray()  # before any run: one line if Ray is not installed
    for runs in expand_controllers(controllers).values():  # an unknown controller or cycle fails here, before any run
        for name in runs:
            make_controller(name, **_controller_options(args, name))
    for name in cycles:
        hev_env.load_cycle(name)
    options = {"trust_policy": True} if args.trust_policy else {}
    progress, done = _progress_reporter(len(cycles) * len(socs), args.quiet)
    try:
        rows = run_benchmark(controllers, cycles, _vehicle(args), soc_initials=socs, controller_options=options,
                             workers=args.workers, progress=progress, backend=args.backend, address=args.address)
    finally:
        done()
    rows = [{k: r[k] for k in ROW_KEYS} for r in rows]
    for r in rows:
        if above_dp(r) and not args.quiet:
            print(f"hev: warning: {r['controller']} on {r['cycle']} scores {r['pct_of_dp']:.2f} % of the DP: "
                  f"{flags(r)}", file=sys.stderr)
    if args.out:
        out = Path(args.out)
        _write(out / "benchmark.csv", lambda p: p.write_text(to_csv(rows)))
        _write_json(out / "benchmark.json", {"rows": rows})
        _write(out / "benchmark.png", lambda p: bar_chart(rows, p))
        if not args.quiet:
            for name in ("benchmark.csv", "benchmark.json", "benchmark.png"):
                print(f"wrote {out / name}", file=sys.stderr)
    if args.json:
        print(json.dumps(_jsonable({"rows": rows})))
    elif not args.quiet:
        print(markdown(rows))
    return 0


def _progress_reporter(jobs: int, quiet: bool):
    """(callback after each job, close): a progress bar on a terminal's stderr, a line per job
    on a redirected one, nothing when quiet or for a single job."""
    if quiet or jobs < 2:
        return None, lambda: None
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=jobs, desc="benchmark", unit="job", file=sys.stderr, leave=False)

        def tick(message):
            bar.set_postfix_str(message)
            bar.update(1)

        return tick, bar.close
    count = iter(range(1, jobs + 1))
    return (lambda message: print(f"benchmark: {message} done ({next(count)}/{jobs})", file=sys.stderr, flush=True),
            lambda: None)


def _soc_list(text: str) -> list[float]:
    """--soc-initial 0.5,0.6,0.7: fractions inside the DP's SOC grid (every run is measured
    against the DP from the same SOC)."""
    from .dp import load_dp_config

    grid = load_dp_config()
    low, high = grid.soc_min + 0.05, grid.soc_max - 0.05  # room for the run to move either way
    values = []
    for item in text.split(","):
        try:
            value = float(item)
        except ValueError:
            raise UsageError(f"--soc-initial {text}: {item.strip()!r} is not a number (expected fractions like 0.5,0.6,0.7)") from None
        if not low <= value <= high:
            raise UsageError(f"--soc-initial {text}: {value:g} is outside {low:.2f}-{high:.2f} (the DP's SOC grid, "
                             f"{grid.soc_min:.2f}-{grid.soc_max:.2f}, with room to move)")
        values.append(value)
    return list(dict.fromkeys(values))


def cmd_train(args) -> int:
    out = Path(args.out or f"runs/{args.algo}")
    command = "hev " + " ".join(sys.argv[1:]) if sys.argv and sys.argv[0].endswith("hev") else " ".join(sys.argv)
    env_overrides = {}
    if args.vehicle:
        env_overrides["vehicle"] = args.vehicle
    if args.action_mode:
        env_overrides["action_mode"] = args.action_mode
    if args.cycle:  # train on this one cycle instead of the configured random mix
        env_overrides.update(cycle=args.cycle, training_cycles=[args.cycle])
    if args.algo == "rllib-ppo":
        return _train_rllib(args, out, command, env_overrides)
    if args.env_runners is not None:
        raise UsageError("--env-runners is for --algo rllib-ppo")
    from .training import train

    try:
        if args.pretrain_episodes is not None and args.pretrain_episodes < 1:
            raise UsageError(f"--pretrain-episodes {args.pretrain_episodes}: expected a whole number >= 1")
        if args.pretrain_episodes is not None and not args.pretrain:
            raise UsageError("--pretrain-episodes goes with --pretrain dp")
        if args.pretrain and args.algo != "ppo":
            raise UsageError(f"--pretrain dp clones into PPO's actor-critic: not for --algo {args.algo}")
        hyper = {"pretrain": args.pretrain, "pretrain_episodes": args.pretrain_episodes}
        path = train(args.algo, out, args.config, args.timesteps, args.n_envs, args.seed, args.resume, command=command,
                     progress=not args.quiet, env_overrides=env_overrides, vec_env=args.vec_env,
                     hyper_overrides={k: v for k, v in hyper.items() if v is not None} or None)
    except KeyboardInterrupt:
        return 130
    if not args.quiet:
        written = [name for name in ("policy.json", "best/policy.json") if (path / name).exists()]
        print(f"trained {args.algo} in {path}: {', '.join(written)}; use it as --controller {args.algo}:{path}")
        print(_evaluation_note(path))
    return 0


def _evaluation_note(run: Path) -> str:
    """What the run's eval.csv holds, or why there is none."""
    from hev_env.yaml_files import read_yaml_file

    params = read_yaml_file(run / "config.yaml", "run configuration")
    params = params if isinstance(params, dict) else {}
    try:
        steps = int(json.loads((run / "checkpoint" / "state.json").read_text())["num_timesteps"])
    except (OSError, ValueError, KeyError, TypeError):
        steps = int(params.get("total_timesteps") or 0)
    freq = int(params.get("eval_freq", 50000))
    if (run / "eval.csv").is_file():
        from .training import evaluated_steps

        try:
            points = evaluated_steps(run)
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            return f"  evaluation: {run / 'eval.csv'} cannot be read ({exc})"
        shown = ", ".join(map(str, points)) if len(points) <= 5 else f"{points[0]}, {points[1]}, ..., {points[-1]}"
        when = f"at {shown} steps" if points else "no evaluation written yet"
        if 0 in points and (run / "pretrain.yaml").is_file():
            when += "; 0 is the policy cloned from the DP, before any RL"
        if len([p for p in points if p > 0]) <= 1 and steps < freq:
            when += f"; the run's {steps} steps are fewer than eval_freq {freq}"
        return f"  evaluation: {run / 'eval.csv'} ({when})"
    if not (params.get("eval_cycles") or params.get("validation_cycles")):
        return "  no evaluation: the configuration has no eval_cycles or validation_cycles"
    return f"  no evaluation: {run / 'eval.csv'} is missing"


def cmd_sweep(args) -> int:
    from .sweep import load_sweep, run_sweep

    sweep = load_sweep(args.config)  # every key and value checked before Ray starts
    out = Path(args.out or "runs/sweep")
    try:
        summary = run_sweep(sweep, out, address=args.address, resume=args.resume)
    except KeyboardInterrupt:
        summary = None
    trials = summary["trials"] if summary else []
    interrupted = summary is None or any(t["status"] == "interrupted" for t in trials)  # Tune takes Ctrl-C itself
    if interrupted:
        print(f"interrupted; continue with: hev sweep {args.config} --out {out} --resume", file=sys.stderr)
        if summary is None:
            return 130
    counts = {status: sum(t["status"] == status for t in trials)
              for status in ("finished", "stopped early", "interrupted", "error")}
    print(f"{len(trials)} trials ({', '.join(f'{n} {s}' for s, n in counts.items() if n)}); wrote {out / 'results.csv'} "
          f"and {out / 'results.md'}", file=sys.stderr)
    best = summary["best"]
    if best is None:
        print("no trial selected a policy", file=sys.stderr)
        return 130 if interrupted else 1
    print(f"best: trial {best['trial']} (seed {best['seed']}, validation {best['validation_l_per_100km']:.3f} L/100 km, "
          f"{best['validation_failed']} failed); its policy in {out / 'best_policy'}: "
          f"--controller {sweep.algo}:{out / 'best_policy'}")
    return 130 if interrupted else 0


def _train_rllib(args, out: Path, command: str, env_overrides: dict) -> int:
    from .rllib import train_rllib

    refused = [name for name, given in (("--config", args.config), ("--resume", args.resume), ("--vec-env", args.vec_env),
                                        ("--pretrain", args.pretrain), ("--pretrain-episodes", args.pretrain_episodes))
               if given]
    if refused:
        raise UsageError(f"{', '.join(refused)}: not for --algo rllib-ppo (its settings are agents/rllib.py's; its "
                         "vehicles are always batched)")
    if not args.cycle:  # the held-out protocol's training mix (configs/ppo_protocol.yml: no UDDS, which FTP-75 holds)
        env_overrides = {"cycle": "random", "training_cycles": ["stop_and_go", "synthetic", "synthetic", "synthetic"],
                         **env_overrides}
    path = train_rllib(out, 100_000 if args.timesteps is None else args.timesteps,
                       1 if args.env_runners is None else args.env_runners, 16 if args.n_envs is None else args.n_envs,
                       args.seed, env_overrides, command=command, progress=not args.quiet)
    if not args.quiet:
        print(f"trained rllib-ppo in {path}: policy.json; use it as --controller ppo:{path}")
    return 0


def cmd_export_policy(args) -> int:
    from hev_env.params import DEFAULT_VEHICLE

    from .learned import TrustedSB3Controller
    from .policy import export_policy, with_whole_law

    if not args.trust_policy:
        raise UsageError("export-policy unpickles the stable-baselines3 files it converts, which can run code: "
                         "pass --trust-policy to confirm you trust them")
    controller = TrustedSB3Controller(args.folder, args.algo)
    sb3_policy = controller.policy
    recorded = sb3_policy.meta.get("vehicle")  # (the run's config.yaml, as its own policies record it)
    if args.vehicle and recorded and args.vehicle != recorded:
        raise UsageError(f"{args.folder}: its run configuration says it was trained on {recorded}, not --vehicle "
                         f"{args.vehicle}")
    vehicle = args.vehicle or recorded
    recorded_dt = sb3_policy.meta.get("control_dt_s")
    if args.control_dt is not None and recorded_dt is not None and abs(args.control_dt - recorded_dt) > 1e-9:
        raise UsageError(f"{args.folder}: its run configuration says it acts every {recorded_dt:g} s, not "
                         f"--control-dt {args.control_dt:g}")
    control_dt = args.control_dt if args.control_dt is not None else (recorded_dt or 1.0)
    if not control_dt > 0:
        raise UsageError(f"--control-dt {control_dt:g} is not allowed: expected a control step above 0 s")
    design = controller.design_kwargs
    if vehicle is None and design.get("action_mode") == "equivalence_residual":
        raise UsageError(f"{args.folder}: nothing records the vehicle it was trained on, and its ECMS law depends on "
                         "it: give --vehicle")
    out = Path(args.out or args.folder)
    env_kwargs = with_whole_law(design, vehicle or DEFAULT_VEHICLE)
    try:
        export_policy(sb3_policy.model, args.algo, out, sb3_policy.normalizer,
                      {"vehicle": vehicle, "control_dt_s": control_dt, "converted_from": str(args.folder),
                       "env_kwargs": env_kwargs})
    except OSError as exc:
        raise UsageError(f"{out}: cannot write: {exc.strerror or exc}") from None
    print(f"wrote {out / 'policy.json'} and {out / 'weights.npz'}; use it as --controller {args.algo}:{out}")
    return 0


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line and status 2, like ours
        self.print_usage(sys.stderr)
        raise UsageError(message)


def _add_vehicle_options(parser, verb: str = "drive") -> None:
    import hev_env

    which = parser.add_mutually_exclusive_group()
    which.add_argument("--vehicle", help=f"a shipped vehicle to {verb}: {', '.join(hev_env.vehicle_names())} "
                                         f"(default {hev_env.DEFAULT_VEHICLE})")
    which.add_argument("--vehicle-file", help="a vehicle YAML file")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a vehicle parameter by dotted key, e.g. vehicle.test_mass_kg=1900 (repeatable)")


TRUST_HELP = ("load a trained policy saved as stable-baselines3's model.zip by unpickling it (which runs any code "
              "inside it): only for files you trust; hev export-policy converts them to the safe format")
CONTROLLER_HELP = ("supervisory controller: rule, ecms, dp, ppo (the shipped policy of the vehicle driven), or a trained run as ppo:PATH, "
                   "sac:PATH, td3:PATH; rule:FILE and ecms:FILE take a parameter file")


def _version() -> str:
    """The installed distribution's version (the package's own when it is not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("hev_env")
    except PackageNotFoundError:
        import hev_env

        return hev_env.__version__


def _add_simulate(sub) -> None:
    sim = sub.add_parser("simulate", help="drive a vehicle over a cycle with a supervisory controller")
    _add_vehicle_options(sim)
    sim.add_argument("--cycle", default="ftp75", help="a built-in cycle (hev cycles) or a CSV/Parquet file (default ftp75)")
    sim.add_argument("--controller", default="rule", help=CONTROLLER_HELP + " (default rule)")
    sim.add_argument("--trust-policy", action="store_true", help=TRUST_HELP)
    sim.add_argument("--soc", type=float, default=0.6, help="initial SOC, a fraction (default 0.6)")
    sim.add_argument("--control-dt", type=float, default=1.0, help="supervisory control step in s (default 1)")
    sim.add_argument("--sample-dt", type=float, help="a trace row every this many s, a multiple of the plant step that "
                                                     "divides the control step, e.g. 0.01 (default: every control step)")
    sim.add_argument("--out", help="folder for trace.csv, metrics.json and run.png")
    sim.add_argument("--json", action="store_true", help="print one JSON object with the metrics")
    sim.add_argument("--quiet", action="store_true", help="print nothing (with --out: just write the files)")
    sim.set_defaults(func=cmd_simulate)


def _add_validate(sub) -> None:
    val = sub.add_parser("validate", help="compare a measured trace with a simulation (the paper's Table II)")
    val.add_argument("--measured", required=True, help="measured trace, CSV or Parquet")
    val.add_argument("--mapping", help="YAML mapping of the measured file's column names and units")
    val.add_argument("--simulated", help="a simulated trace (trace.csv of hev simulate); without it the vehicle is "
                                         "simulated driving the measured speed (or --cycle)")
    _add_vehicle_options(val, "simulate")
    val.add_argument("--cycle", help="cycle to simulate (default: the measured speed)")
    val.add_argument("--controller", default="rule", help=CONTROLLER_HELP + " (default rule)")
    val.add_argument("--trust-policy", action="store_true", help=TRUST_HELP)
    val.add_argument("--signals", help="comma-separated signals (default: all both traces have)")
    val.add_argument("--max-delay", type=float, default=10.0, help="largest delay searched, s (default 10)")
    val.add_argument("--out", help="folder for validation.json and one figure per signal")
    val.add_argument("--json", action="store_true", help="print one JSON object")
    val.set_defaults(func=cmd_validate)


def _add_benchmark(sub) -> None:
    ben = sub.add_parser("benchmark", help="fuel economy of supervisory controllers against the DP optimum")
    ben.add_argument("--controllers", default="rule,ecms,dp,ppo",
                     help="comma-separated controllers (default rule,ecms,dp,ppo); " + CONTROLLER_HELP)
    ben.add_argument("--cycles", default="ftp75,hwfet,stop_and_go,wltc,nedc",
                     help="comma-separated names or files (default ftp75,hwfet,stop_and_go,wltc,nedc)")
    ben.add_argument("--soc-initial", default="0.6",
                     help="comma-separated initial SOCs, each run from each, inside the DP's SOC grid with 0.05 to "
                          "spare (default 0.6)")
    ben.add_argument("--workers", type=int, help="parallel processes over cycles and SOCs (default: one per core)")
    ben.add_argument("--backend", choices=("local", "ray"), default="local",
                     help="where the cycle x SOC jobs run: local processes (default) or Ray tasks "
                          "(a local Ray instance, --address or RAY_ADDRESS; needs the scale extra)")
    ben.add_argument("--address", help="with --backend ray: the Ray cluster, e.g. ray://head:10001 or auto")
    ben.add_argument("--quiet", action="store_true", help="no progress, warnings or table (with --out: just the files)")
    _add_vehicle_options(ben)
    ben.add_argument("--trust-policy", action="store_true", help=TRUST_HELP)
    ben.add_argument("--out", help="folder for benchmark.csv, benchmark.json and benchmark.png")
    ben.add_argument("--json", action="store_true", help='print one JSON object {"rows": [...]}')
    ben.set_defaults(func=cmd_benchmark)


def _add_train(sub) -> None:
    tr = sub.add_parser("train", help="train a stable-baselines3 agent on the environment (needs the rl extra)")
    tr.add_argument("--algo", choices=("ppo", "sac", "td3", "rllib-ppo"), default="ppo",
                    help="the algorithm (default ppo; rllib-ppo: RLlib's PPO, the scale extra)")
    tr.add_argument("--config", help="hyperparameter YAML with a section per algorithm (default: the shipped hyperparams.yml)")
    tr.add_argument("--vehicle", help="the vehicle to train on (overrides the config's env_kwargs.vehicle)")
    tr.add_argument("--cycle", help="train on this one cycle, a name or file (default: the config's random mix)")
    tr.add_argument("--action-mode", choices=ACTION_MODES, help="the action design (overrides the config's "
                    "env_kwargs.action_mode; the environment's manual describes each)")
    tr.add_argument("--timesteps", type=int, help="total environment steps (overrides the config)")
    tr.add_argument("--n-envs", type=int, help="vehicles trained on at once (overrides the config)")
    tr.add_argument("--vec-env", choices=("batched", "subproc"),
                    help="batched (the default): the --n-envs vehicles in this process, one compiled call per step; "
                         "subproc: a process per vehicle (SB3's SubprocVecEnv)")
    tr.add_argument("--pretrain", choices=("dp",), help="before RL, clone the DP's choices on the training cycles "
                    "into the policy (PPO; hev_agents.pretrain; default: the config's, none)")
    tr.add_argument("--pretrain-episodes", type=int, help="--pretrain: DP-solved training episodes to clone (default 32)")
    tr.add_argument("--seed", type=int, default=0, help="seed of the run: networks, environments, exploration (default 0)")
    tr.add_argument("--env-runners", type=int, help="rllib-ppo: RLlib's env runner processes, each with --n-envs "
                                                    "vehicles (default 1)")
    tr.add_argument("--out", help="run folder (default runs/ALGO)")
    tr.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    tr.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    tr.set_defaults(func=cmd_train)


def _add_sweep(sub) -> None:
    sw = sub.add_parser("sweep", help="seeds x hyperparameters on Ray Tune, each trial a hev train run (the scale and "
                                      "rl extras)")
    sw.add_argument("config", help="the sweep file (YAML: a sweep: section; see agents/sweep.py)")
    sw.add_argument("--out", help="the sweep's folder (default runs/sweep)")
    sw.add_argument("--address", help="a Ray cluster (ray://head:10001, auto; default RAY_ADDRESS, else a local "
                                      "instance on every core)")
    sw.add_argument("--resume", action="store_true", help="continue the sweep in --out (Tune's experiment restore: "
                                                          "only for a folder this tool wrote)")
    sw.set_defaults(func=cmd_sweep)


def _add_export_policy(sub) -> None:
    exp = sub.add_parser("export-policy", help="convert a stable-baselines3 model.zip (and vecnormalize.pkl) to the "
                                               "project's safe policy format")
    exp.add_argument("folder", help="a folder with model.zip (or the zip itself)")
    exp.add_argument("--algo", choices=("ppo", "sac", "td3"), default="ppo", help="its algorithm (default ppo)")
    exp.add_argument("--vehicle", help="the vehicle it was trained on (default: its run configuration's; recorded, "
                                       "runs on another vehicle are refused)")
    exp.add_argument("--control-dt", type=float, help="its control step in s (default: its run configuration's, or 1)")
    exp.add_argument("--out", help="folder for policy.json and weights.npz (default: the same folder)")
    exp.add_argument("--trust-policy", action="store_true", help="confirm that you trust the files: reading them runs "
                                                                 "any code pickled inside")
    exp.set_defaults(func=cmd_export_policy)


def _add_cycles(sub) -> None:
    cyc = sub.add_parser("cycles", help="list the built-in drive cycles")
    cyc.add_argument("--json", action="store_true", help='print one JSON object {"cycles": [...]}')
    cyc.set_defaults(func=cmd_cycles)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="hev", description="Power-split hybrid vehicle simulation (hev_env).")
    parser.add_argument("--version", action="version", version=f"hev_env {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add_simulate(sub)
    _add_validate(sub)
    _add_benchmark(sub)
    _add_train(sub)
    _add_sweep(sub)
    _add_export_policy(sub)
    _add_cycles(sub)
    return parser

COMPILING_COMMANDS = ("simulate", "validate", "benchmark", "train")


def _say_if_compiling(args) -> None:
    """The first run in a fresh environment compiles the plant: say so rather than sit silent."""
    from hev_env.plant._jit import compiles_first

    if args.command == "validate" and args.simulated:  # two traces compared: nothing to compile
        return
    if args.command in COMPILING_COMMANDS and not getattr(args, "quiet", False) and compiles_first():
        print("hev: compiling the plant, once, about 20 s (later runs start in a second)", file=sys.stderr, flush=True)


def _warning_formatter(previous):
    """A ``warnings.formatwarning`` that prints the project's own warnings as one ``hev: warning:``
    line and hands the others to ``previous``."""
    import hev_env

    own = (Path(__file__).resolve().parent, Path(hev_env.__file__).resolve().parent)

    def format_warning(message, category, filename, lineno, line=None):
        if any(Path(filename).resolve().is_relative_to(folder) for folder in own):
            return f"hev: warning: {message}\n"
        return previous(message, category, filename, lineno, line)

    return format_warning


def main(argv: Sequence[str] | None = None) -> int:
    previous = warnings.formatwarning
    warnings.formatwarning = _warning_formatter(previous)
    try:
        args = build_parser().parse_args(argv)
        _say_if_compiling(args)
        return args.func(args)
    except (UsageError, HevError) as exc:
        print(f"hev: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("hev: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.formatwarning = previous


if __name__ == "__main__":
    sys.exit(main())
