# The design that learns (equivalence_factor) with its factor lagged (factor_time_constant_s: the
# chooser's factor follows the agent's through a first-order lag of 10 s), on the held-out
# protocol (ppo_protocol.yml), against sweep_designs.yml's three seeds without the lag:
#   hev sweep configs/sweep_factor_lag.yml --out runs/factor_lag
# three seeds, trained from scratch, 500 000 steps each; ranked on the validation cycles alone.
# (Lagging the shipped policy's factor after training raised its FTP-75 from 96.0 to 97.1 % of
# the DP but ended a validation cycle beyond 0.02: python scripts/lag_probe.py. Trained with the
# lag, the three seeds pass every validation cycle and score FTP-75 96.2 % (96.0-96.5), 2.3-2.9
# min a trial on one CPU of a 2-core machine, two at once: README, "Learned policies".)
sweep:
  algo: ppo
  config: ppo_protocol.yml
  seeds: [0, 1, 2]
  search: grid
  cpus_per_trial: 1
  space:
    env_kwargs.action_mode: {grid: [equivalence_factor]}
    env_kwargs.factor_time_constant_s: {grid: [10.0]}
