# Residual RL on the Prius's shipped ECMS (action_mode equivalence_residual, as sweep_residual.yml
# for the Escape) on the held-out protocol (ppo_protocol.yml), with the protocol's exploration:
#   hev sweep configs/sweep_prius_residual.yml --out runs/prius_residual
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
    env_kwargs.action_mode: {grid: [equivalence_residual]}
    policy_kwargs: {grid: [{net_arch: [64, 64], log_std_init: -1.6}]}
