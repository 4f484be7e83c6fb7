# The configuration of the first shipped PPO policy (retired: agents/policies/ppo_escape_hybrid_2005
# is now the held-out protocol's, configs/ppo_protocol.yml) and of agents/hyperparams.yml's ppo:
#   hev train --algo ppo --config configs/ppo_shipped.yml --seed 0 --out runs/ppo_shipped
# It trains on udds, which FTP-75 holds: its ftp75 figures are not held out (protocol.yaml says so).
# The shipped files were the run's best/ policy: the one that did best on the validation cycles
# (random cycles fixed by their seeds, which training practically never draws). Trained on udds,
# stop_and_go and fresh random city/highway cycles, with randomised initial SOC, mass and speed
# trace; within the run ftp75 and hwfet are reported (eval.csv) but never used to choose (the
# design below was chosen from pilot runs' ftp75 and hwfet results).
ppo:
  policy: MlpPolicy
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_3.0e-4        # falls linearly to zero: the final policies settle
  gamma: 0.99                      # a 100 s horizon: the battery term books each decision's cost at once
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  # a narrow initial exploration (std 0.2 in action units, 20 kW of engine power): with the
  # default std of 1 up to half of all exploratory actions switch the engine off, and the mean of such
  # a policy is a poor deterministic controller (pilot runs: held-out mpg 3-5 % lower at 150k steps)
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.6}
  normalize: true
  n_envs: 2
  total_timesteps: 1000000
  env_kwargs:
    cycle: random
    # (the same configuration with action_min_power_w: 10000, a floor on a running engine's power,
    # was trained too: it did 1-3 % better on ftp75/hwfet, but none of its policies was
    # charge-sustaining on all four validation cycles, so this run, which had two - at 500 000 and
    # 600 000 steps - was shipped)
    training_cycles: [udds, stop_and_go, synthetic, synthetic]
    # battery 0.85: the equivalence factor of the charge-sustaining optimum (about 2.8 J/J, what
    # the DP's choices imply) over the benchmark's SOC correction (3.27 J/J), so that charging is
    # not worth more than it costs. soc 400 and regen_reserve 0.45 (EST: in a pilot policy's
    # hwfet trace the final stop from 23 m/s returned 0.035 of the 0.078 SOC of kinetic energy): pilot runs with soc 30-100 and a target fixed at 0.6 ended
    # ftp75 and hwfet 0.04-0.09 SOC high, the SOC the final stop's regeneration adds
    reward_weights: {battery: 0.85, soc: 400.0, regen_reserve: 0.45}
    randomize: {soc_initial: [0.5, 0.7], mass_fraction: [-0.05, 0.05], speed_scale: [0.9, 1.1]}
  eval_cycles: [hwfet, ftp75]
  validation_cycles: ["synthetic:1001", "synthetic:1002", "synthetic:1003", "synthetic:1004"]
  eval_freq: 50000
  checkpoint_freq: 50000
