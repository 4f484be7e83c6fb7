# Urban driving in training and validation (ppo_protocol_urban.yml), the design that learns
# (equivalence_factor), against sweep_designs.yml's three seeds on the first protocol:
#   hev sweep configs/sweep_urban.yml --out runs/urban
# four seeds, trained from scratch, 500 000 steps each; ranked on the validation cycles alone.
sweep:
  algo: ppo
  config: ppo_protocol_urban.yml
  seeds: [0, 1, 2, 3]
  search: grid
  cpus_per_trial: 1
  space:
    env_kwargs.action_mode: {grid: [equivalence_factor]}
