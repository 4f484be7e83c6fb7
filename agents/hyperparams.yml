# Training hyperparameters per algorithm (rl-baselines3-zoo style; command-line options win).
# env_kwargs go to hev_env/PowerSplitHEV-v0. The ppo section is the first shipped policy's
# configuration (configs/ppo_shipped.yml, with its reasons); sac and td3 share its environment but
# are not tuned. It trains on udds, which FTP-75 holds: its ftp75 figures are not held out (hev
# train warns, protocol.yaml says so); configs/ppo_protocol.yml keeps every test cycle out.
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
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.6}
  normalize: true
  n_envs: 2
  total_timesteps: 1000000
  env_kwargs:
    cycle: random
    training_cycles: [udds, stop_and_go, synthetic, synthetic]
    reward_weights: {battery: 0.85, soc: 400.0, regen_reserve: 0.45}
    randomize: {soc_initial: [0.5, 0.7], mass_fraction: [-0.05, 0.05], speed_scale: [0.9, 1.1]}
  eval_cycles: [hwfet, ftp75]
  validation_cycles: ["synthetic:1001", "synthetic:1002", "synthetic:1003", "synthetic:1004"]
  eval_freq: 50000
  checkpoint_freq: 50000
sac:
  policy: MlpPolicy
  learning_rate: 3.0e-4
  buffer_size: 200000
  batch_size: 256
  gamma: 0.995
  learning_starts: 5000
  policy_kwargs: {net_arch: [64, 64]}
  normalize: true
  n_envs: 1
  total_timesteps: 300000
  env_kwargs:
    cycle: random
    training_cycles: [udds, stop_and_go, synthetic, synthetic]
    reward_weights: {battery: 0.85, soc: 400.0, regen_reserve: 0.45}
    randomize: {soc_initial: [0.5, 0.7]}
  eval_cycles: [hwfet, ftp75]
  validation_cycles: ["synthetic:1001", "synthetic:1002", "synthetic:1003", "synthetic:1004"]
  eval_freq: 25000
  checkpoint_freq: 10000
td3:
  policy: MlpPolicy
  learning_rate: 3.0e-4
  buffer_size: 200000
  batch_size: 256
  gamma: 0.995
  learning_starts: 5000
  policy_kwargs: {net_arch: [64, 64]}
  normalize: true
  n_envs: 1
  total_timesteps: 300000
  env_kwargs:
    cycle: random
    training_cycles: [udds, stop_and_go, synthetic, synthetic]
    reward_weights: {battery: 0.85, soc: 400.0, regen_reserve: 0.45}
    randomize: {soc_initial: [0.5, 0.7]}
  eval_cycles: [hwfet, ftp75]
  validation_cycles: ["synthetic:1001", "synthetic:1002", "synthetic:1003", "synthetic:1004"]
  eval_freq: 25000
  checkpoint_freq: 10000
