# Issue 15's longer search on the design that learns (equivalence_factor, sweep_designs.yml):
#   hev sweep configs/sweep_long.yml --out runs/long
# eight more seeds at 1 000 000 steps each (twice the protocol's), from scratch, on the same
# held-out protocol; ranked on the validation cycles alone. 6.2-13.7 min a trial (10.4 on average)
# on one CPU of a 2-core machine, two trials at once, while other work shared the machine.
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [3, 4, 5, 6, 7, 8, 9, 10]
  search: grid
  timesteps: 1000000
  cpus_per_trial: 1
  space:
    env_kwargs.action_mode: {grid: [equivalence_factor]}
