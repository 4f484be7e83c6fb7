# The Prius's shipped policy: the design the Escape's PPO sweep ranked first on its validation
# cycles (equivalence_factor, sweep_designs.yml), three seeds on the same protocol:
#   hev sweep configs/sweep_prius.yml --out runs/prius
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [0, 1, 2]
  search: grid
  cpus_per_trial: 1
  space:
    env_kwargs.vehicle: {grid: [prius_2010]}
    env_kwargs.action_mode: {grid: [equivalence_factor]}
