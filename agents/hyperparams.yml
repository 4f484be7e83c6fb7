# Training hyperparameters per algorithm (rl-baselines3-zoo style; command-line options win).
# env_kwargs go to hev_env/PowerSplitHEV-v0; training cycles exclude the evaluation cycles.
ppo:
  policy: MlpPolicy
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64]}
  normalize: true
  n_envs: 2
  total_timesteps: 1000000
  env_kwargs:
    cycle: random
    training_cycles: [udds, stop_and_go]
    randomize: {soc_initial: [0.5, 0.7], mass_fraction: [-0.05, 0.05], speed_scale: [0.9, 1.1]}
  eval_cycles: [hwfet, ftp75]
  eval_freq: 50000
  checkpoint_freq: 20000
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
    training_cycles: [udds, stop_and_go]
    randomize: {soc_initial: [0.5, 0.7]}
  eval_cycles: [hwfet, ftp75]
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
    training_cycles: [udds, stop_and_go]
    randomize: {soc_initial: [0.5, 0.7]}
  eval_cycles: [hwfet, ftp75]
  eval_freq: 25000
  checkpoint_freq: 10000
