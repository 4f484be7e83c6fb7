# Issue 15's comparison of action designs under the held-out protocol (ppo_protocol.yml):
#   hev sweep configs/sweep_designs.yml --out runs/designs
# three seeds of each design, trained from scratch, 500 000 steps each; ranked on the validation
# cycles alone. 9 trials of one CPU.
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [0, 1, 2]
  search: grid
  cpus_per_trial: 1
  space:
    env_kwargs.action_mode: {grid: [engine_power, torque_split, equivalence_factor]}
