# Issue 15's learning from the DP under the held-out protocol (ppo_protocol.yml):
#   hev sweep configs/sweep_pretrain.yml --out runs/pretrain
# three seeds of three designs, each first cloned from 32 DP-solved training episodes (hev train
# --pretrain dp), then trained as sweep_designs.yml's runs are: compare with sweep_designs.yml and
# (for equivalence_factor_soc) sweep_soc_reference.yml.
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [0, 1, 2]
  search: grid
  cpus_per_trial: 1
  space:
    env_kwargs.action_mode: {grid: [engine_power, equivalence_factor, equivalence_factor_soc]}
    pretrain: {grid: [dp]}
