# A sweep of the first shipped PPO configuration (hev sweep configs/sweep_ppo.yml --out runs/sweep;
# the held-out protocol's sweeps are sweep_designs.yml and the others it names):
# three seeds of each of four designs, the floor on a running engine's power request and the
# learning rate, every trial a 1M-step hev train run ranked on the validation cycles of
# ppo_shipped.yml. 12 trials of one CPU each (README, "Sweeps on Ray").
sweep:
  algo: ppo
  config: ppo_shipped.yml          # relative to this file
  seeds: [0, 1, 2]
  search: grid
  cpus_per_trial: 1
  early_stopping: {grace_period: 6, reduction_factor: 2}   # ASHA, in evaluations (one per 50 000 steps)
  space:
    env_kwargs.action_min_power_w: {grid: [0, 10000]}
    learning_rate: {grid: [lin_3.0e-4, lin_1.0e-4]}
