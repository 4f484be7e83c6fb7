# The equivalence_factor_soc design (ECMS's base factor and SOC reference set by the agent) trained
# from scratch under the held-out protocol, as sweep_designs.yml's three designs are:
#   hev sweep configs/sweep_soc_reference.yml --out runs/soc_reference
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [0, 1, 2]
  search: grid
  cpus_per_trial: 1
  space:
    env_kwargs.action_mode: {grid: [equivalence_factor_soc]}
