"""Wall time of a PPO training run of the shipped configuration, batched against subprocess envs.

    python scripts/bench_train.py [--timesteps 100000] [--config configs/ppo_shipped.yml] [--n-envs N]

Runs ``hev train`` once with ``--vec-env batched`` (the vehicles in this process, one compiled
call per step) and once with ``--vec-env subproc`` (SB3's SubprocVecEnv, a process per vehicle),
same configuration, seed and steps, one after the other, and prints each wall time, its env
steps per second and the ratio. Everything a run does counts: rollouts, PPO's updates, and the
evaluations on the validation and reported cycles every ``eval_freq`` steps (a shorter run keeps
the configuration's proportion of them: one per 50,000 steps in the shipped one). ``--n-envs N``
trains N vehicles at once with the same rollout (``n_steps`` divided by N/n_envs), to show how each
way scales; the shipped configuration has 2.
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml


def run(kind: str, config: str, timesteps: int, folder: Path) -> float:
    command = ["hev", "train", "--config", config, "--timesteps", str(timesteps), "--vec-env", kind,
               "--out", str(folder / kind), "--quiet"]
    start = time.perf_counter()
    subprocess.run(command, check=True)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=100_000)
    parser.add_argument("--config", default=str(Path(__file__).resolve().parent.parent / "configs" / "ppo_shipped.yml"))
    parser.add_argument("--n-envs", type=int, help="vehicles at once (default: the configuration's)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        config = args.config
        if args.n_envs:
            sections = yaml.safe_load(Path(config).read_text())
            ppo = sections["ppo"]
            rollout = ppo.get("n_steps", 2048) * ppo.get("n_envs", 1)
            ppo["n_envs"], ppo["n_steps"] = args.n_envs, rollout // args.n_envs
            config = str(Path(tmp) / "config.yml")
            Path(config).write_text(yaml.safe_dump(sections))
        walls = {kind: run(kind, config, args.timesteps, Path(tmp)) for kind in ("batched", "subproc")}
    for kind, wall in walls.items():
        print(f"{kind:8s} {wall:7.1f} s for {args.timesteps} steps ({args.timesteps / wall:,.0f} env steps/s; "
              f"{wall * 1e6 / args.timesteps / 60:.1f} min per million steps)")
    print(f"batched is {walls['subproc'] / walls['batched']:.2f}x faster than subproc")
    return 0


if __name__ == "__main__":
    sys.exit(main())
