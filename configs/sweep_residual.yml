# Residual RL on the shipped ECMS (action_mode equivalence_residual: the agent changes the factor
# of ECMS's own adaptive law by up to +-0.5; a0 = 0 is ECMS) on the held-out protocol
# (ppo_protocol.yml), with the protocol's exploration (log_std_init -1.6: a factor change of about
# 0.1 standard deviation) and a wider one (-0.7: about 0.25):
#   hev sweep configs/sweep_residual.yml --out runs/residual
# three seeds of each, trained from scratch, 400 000 steps each; ranked on the validation cycles alone.
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [0, 1, 2]
  search: grid
  timesteps: 400000
  cpus_per_trial: 1
  space:
    env_kwargs.action_mode: {grid: [equivalence_residual]}
    policy_kwargs: {grid: [{net_arch: [64, 64], log_std_init: -1.6}, {net_arch: [64, 64], log_std_init: -0.7}]}
