# The Prius's longer search (as sweep_long.yml for the Escape): four more seeds of its shipped
# design at 1 000 000 steps each, on the same held-out protocol, ranked on the validation alone:
#   hev sweep configs/sweep_prius_long.yml --out runs/prius_long
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [3, 4, 5, 6]
  search: grid
  timesteps: 1000000
  cpus_per_trial: 1
  space:
    env_kwargs.vehicle: {grid: [prius_2010]}
    env_kwargs.action_mode: {grid: [equivalence_factor]}
