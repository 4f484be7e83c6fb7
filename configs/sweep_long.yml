# Issue 15's longer search on the design that learns (equivalence_factor, sweep_designs.yml):
#   hev sweep configs/sweep_long.yml --out runs/long
# eight more seeds at 1 000 000 steps each (twice the protocol's), from scratch, on the same
# held-out protocol; ranked on the validation cycles alone. About 7.5 min a trial on one CPU of
# this 2-core machine, two trials at once.
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [3, 4, 5, 6, 7, 8, 9, 10]
  search: grid
  timesteps: 1000000
  cpus_per_trial: 1
  space:
    env_kwargs.action_mode: {grid: [equivalence_factor]}
