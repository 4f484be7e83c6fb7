"""Speed of the environment: steps per second, single and batched, and where the time goes.

    python scripts/bench_env.py [--cycle ftp75] [--vehicles 16] [--repeats 3]

Prints medians over ``--repeats`` runs of full episodes, every vehicle under the same cheap
SOC-feedback policy:
* one hev_env/PowerSplitHEV-v0 (wall time, env steps/s), and the same cycle through DriveSession
  alone (the compiled driver + low-level + plant loop), so the difference is the cost of the
  Python layer (observation, reward, info) per step;
* the batched environment (PowerSplitHEVVectorEnv) of ``--vehicles`` vehicles: env steps/s in
  total, its ratio to the single env's, the compiled kernel's share, and the memory per vehicle;
* Gymnasium's AsyncVectorEnv of two single envs (a process each), for comparison.
"""

import argparse
import os
import statistics
import time

import gymnasium as gym
import numba
import numpy as np

import hev_env
import hev_env.envs.vector as vector
from hev_env.control.operating_line import operating_line
from hev_env.envs import ENV_ID, PowerSplitHEVVectorEnv
from hev_env.simulation import DriveSession

SOC = hev_env.envs.observation.NAMES.index("soc")


def policy(obs) -> np.ndarray:
    """A cheap charge-sustaining policy: engine power rises as the SOC falls below 0.6."""
    soc = 0.5 * (obs[SOC] + 1.0)
    return np.array([min(max(0.15 + 8.0 * (0.6 - soc), -1.0), 1.0), -1.0], dtype=np.float32)


def batch_policy(obs) -> np.ndarray:
    """:func:`policy` for a batch of observations, a row each."""
    actions = np.full((obs.shape[0], 2), -1.0, dtype=np.float32)
    actions[:, 0] = np.minimum(np.maximum(0.15 + 8.0 * (0.6 - 0.5 * (obs[:, SOC] + 1.0)), -1.0), 1.0)
    return actions


def episode(env) -> tuple[float, int]:
    obs, _ = env.reset(seed=0)
    start, steps, done = time.perf_counter(), 0, False
    while not done:
        obs, _, term, trunc, _ = env.step(policy(obs))
        steps += 1
        done = term or trunc
    return time.perf_counter() - start, steps


def session_only(cycle) -> float:
    vehicle = hev_env.load_vehicle()
    session = DriveSession(vehicle, hev_env.load_cycle(cycle))
    max_power = operating_line(vehicle.engine).max_power_w
    start = time.perf_counter()
    while not session.done:
        soc = session.inputs().soc
        session.step(max(0.15 + 8.0 * (0.6 - soc), 0.0) * max_power, False)
    return time.perf_counter() - start


def batched_episode(vec) -> tuple[float, int, float]:
    """Every vehicle's first episode (the same cycle: they end together); wall time, env steps,
    time in the compiled kernel."""
    kernel, spent = vector.drive_batch, [0.0]

    def timed(*args):
        t = time.perf_counter()
        kernel(*args)
        spent[0] += time.perf_counter() - t

    vector.drive_batch = timed
    try:
        obs, _ = vec.reset(seed=0)
        start, steps, done = time.perf_counter(), 0, np.zeros(vec.num_envs, dtype=bool)
        while not done.all():
            obs, _, term, trunc, _ = vec.step(batch_policy(obs))
            steps += int((~done).sum())
            done |= term | trunc
        return time.perf_counter() - start, steps, spent[0]
    finally:
        vector.drive_batch = kernel


def resident_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def memory_per_vehicle_mb(cycle: str, vehicles: int) -> float:
    """The resident memory a batch adds per vehicle, after a full episode (its session's trace
    arrays included)."""
    before = resident_mb()
    vec = PowerSplitHEVVectorEnv(vehicles, cycle=cycle)
    batched_episode(vec)
    return (resident_mb() - before) / vehicles


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycle", default="ftp75")
    parser.add_argument("--vehicles", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"{os.cpu_count()} cores, numba {numba.__version__} with {numba.config.NUMBA_NUM_THREADS} threads")
    env = gym.make(ENV_ID, cycle=args.cycle).unwrapped  # no checker wrappers in the timing
    episode(env)  # compile and warm the caches
    runs = [episode(env) for _ in range(args.repeats)]
    wall = statistics.median(r[0] for r in runs)
    steps = runs[0][1]
    single = steps / wall
    core = statistics.median(session_only(args.cycle) for _ in range(args.repeats))
    plant_steps = steps * env.session.steps_per_row
    print(f"{args.cycle}: {steps} env steps of {env.control_dt_s:g} s, {plant_steps} plant steps of {env.dt_s * 1e3:g} ms")
    print(f"  single env          {wall:.3f} s per episode ({single:,.0f} env steps/s)")
    print(f"  compiled loop only  {core:.3f} s   ({core / plant_steps * 1e9:.0f} ns per plant step)")
    print(f"  Python layer        {(wall - core) / steps * 1e6:.1f} us per env step (observation, reward, info)")

    vec = PowerSplitHEVVectorEnv(args.vehicles, cycle=args.cycle)
    batched_episode(vec)  # compile
    runs = [batched_episode(vec) for _ in range(args.repeats)]
    wall, steps, kernel = (statistics.median(r[i] for r in runs) for i in range(3))
    print(f"  batched x{args.vehicles:<3}        {wall:.3f} s for {steps} env steps ({steps / wall:,.0f} env steps/s, "
          f"{steps / wall / single:.2f}x the single env); kernel {kernel / wall:.0%}, Python "
          f"{(wall - kernel) / (steps / args.vehicles) * 1e6:.0f} us per batch step")
    print(f"  memory              {memory_per_vehicle_mb(args.cycle, 64):.2f} MB per vehicle (a batch of 64)")

    async_vec = gym.vector.AsyncVectorEnv([lambda: gym.make(ENV_ID, cycle=args.cycle) for _ in range(2)])
    async_vec.reset(seed=0)
    actions = np.tile(np.array([0.15, -1.0], dtype=np.float32), (2, 1))
    n = min(steps, 500)
    start = time.perf_counter()
    for _ in range(n):
        async_vec.step(actions)
    elapsed = time.perf_counter() - start
    async_vec.close()
    print(f"  AsyncVectorEnv x2   {2 * n / elapsed:,.0f} env steps/s in total")


if __name__ == "__main__":
    main()
