# Issue 15: the two ECMS-based designs retrained on ECMS's 96 engine powers (env_kwargs.power_levels
# 96; the policies shipped before it trained on the chooser's default 24) on the held-out protocol
# (ppo_protocol.yml), with the protocol's exploration:
#   hev sweep configs/sweep_levels96.yml --out runs/levels96
# three seeds of each design, trained from scratch, 500 000 steps each; ranked on the validation
# cycles alone.
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [0, 1, 2]
  search: grid
  timesteps: 500000
  cpus_per_trial: 1
  space:
    env_kwargs.power_levels: {grid: [96]}
    env_kwargs.action_mode: {grid: [equivalence_factor, equivalence_residual]}
