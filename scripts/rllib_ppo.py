"""PPO from RLlib (Ray's new API stack) on the batched environment.

    pip install torch==2.13.0 && pip install -e ".[scale]"     # Ray with RLlib
    python scripts/rllib_ppo.py [--iterations 5] [--env-runners 1] [--vehicles 16] [--cycle stop_and_go]

Each of RLlib's env runners builds its vehicles with ``gymnasium.make_vec(...,
vectorization_mode="vector_entry_point")``, that is one PowerSplitHEVVectorEnv of
``--vehicles`` vehicles stepped by one compiled call. The env id carries its module
(``hev_env:hev_env/PowerSplitHEV-v0``) because the runners are fresh processes that have not
imported hev_env: with the plain id they fail with "Namespace hev_env not found". Prints the
mean episode return and the env steps sampled per second of each training iteration.
``hev train --algo rllib-ppo`` does the same and writes the policy (agents/rllib.py).
"""

import argparse
import time

from hev_agents.rllib import ppo_config


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=5)
    parser.add_argument("--env-runners", type=int, default=1)
    parser.add_argument("--vehicles", type=int, default=16)
    parser.add_argument("--cycle", default="stop_and_go")
    args = parser.parse_args()
    import ray

    ray.init(num_cpus=max(2, args.env_runners + 1), include_dashboard=False, log_to_driver=False)
    try:
        algo = ppo_config({"cycle": args.cycle}, args.env_runners, args.vehicles).build_algo()
        for i in range(args.iterations):
            start = time.perf_counter()
            result = algo.train()
            runners = result["env_runners"]
            steps = runners.get("num_env_steps_sampled", float("nan"))
            print(f"iteration {i + 1}: mean episode return {runners.get('episode_return_mean', float('nan')):.1f}, "
                  f"{steps / (time.perf_counter() - start):,.0f} env steps/s sampled and trained")
        algo.stop()
    finally:
        ray.shutdown()


if __name__ == "__main__":
    main()
