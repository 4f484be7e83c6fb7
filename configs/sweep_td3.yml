# TD3 on the held-out protocol (ppo_protocol.yml's td3 section) with the design the PPO sweep's
# validation ranked first (equivalence_factor, sweep_designs.yml):
#   hev sweep configs/sweep_td3.yml --out runs/td3
sweep:
  algo: td3
  config: ppo_protocol.yml
  seeds: [0, 1, 2]
  search: grid
  cpus_per_trial: 1
  space:
    env_kwargs.action_mode: {grid: [equivalence_factor]}
