# Issue 15: residual RL on the Prius's ECMS (action_mode equivalence_residual) on ECMS's 96 engine
# powers (env_kwargs.power_levels 96; sweep_prius_residual.yml's on the chooser's default 24), on
# the held-out protocol (ppo_protocol.yml); seed 0 is the shipped Prius policy:
#   hev sweep configs/sweep_prius_levels96.yml --out runs/prius_levels96
# three seeds trained from scratch, 400 000 steps each; ranked on the validation cycles alone.
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [0, 1, 2]
  search: grid
  timesteps: 400000
  cpus_per_trial: 1
  space:
    env_kwargs.vehicle: {grid: [prius_2010]}
    env_kwargs.power_levels: {grid: [96]}
    env_kwargs.action_mode: {grid: [equivalence_residual]}
