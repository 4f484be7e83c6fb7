# The held-out protocol of the learned policies, PPO and (below) SAC and TD3 (hev train --config
# configs/ppo_protocol.yml, or the sweeps configs/sweep_*.yml): the first (retired) shipped PPO
# settings (ppo_shipped.yml) with the cycles kept apart, as written to each run's protocol.yaml:
#   training:   stop_and_go and fresh random city/highway cycles (no UDDS: FTP-75 holds the UDDS)
#   validation: six random cycles fixed by their seeds; they alone choose the run's best/ policy
#   test:       ftp75, udds, hwfet, wltc, nedc - reported in eval.csv, never used to choose
# 16 vehicles in the batched env, 128 steps each per update (the shipped 2 x 1024 = 2048 a rollout).
# A trial of 500 000 steps takes 3-5.5 min on one CPU of this machine, two running at once.
ppo:
  policy: MlpPolicy
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.6}
  normalize: true
  n_envs: 16
  total_timesteps: 500000          # (the first shipped run: 1M; its validation chose the policy at 600k)
  env_kwargs: &protocol_env
    cycle: random
    training_cycles: [stop_and_go, synthetic, synthetic, synthetic]
    reward_weights: {battery: 0.85, soc: 400.0, regen_reserve: 0.45}
    randomize: {soc_initial: [0.5, 0.7], mass_fraction: [-0.05, 0.05], speed_scale: [0.9, 1.1]}
  eval_cycles: &protocol_test [ftp75, udds, hwfet, wltc, nedc]
  validation_cycles: &protocol_validation ["synthetic:1001", "synthetic:1002", "synthetic:1003", "synthetic:1004",
                                           "synthetic:1005", "synthetic:1006"]
  eval_freq: 50000
  checkpoint_freq: 50000

# The off-policy algorithms on the same protocol (the same environment and cycles, by YAML
# reference): 16 vehicles, two gradient steps per batch step (every 16 transitions), 100 000 steps
# (about 8 min a trial on one CPU here: 200 env steps/s).
sac:
  policy: MlpPolicy
  learning_rate: 3.0e-4
  buffer_size: 200000
  batch_size: 256
  gamma: 0.99
  learning_starts: 5000
  train_freq: 1
  gradient_steps: 2
  policy_kwargs: {net_arch: [64, 64]}
  normalize: true
  n_envs: 16
  total_timesteps: 100000
  env_kwargs: *protocol_env
  eval_cycles: *protocol_test
  validation_cycles: *protocol_validation
  eval_freq: 25000
  checkpoint_freq: 25000
td3:
  policy: MlpPolicy
  learning_rate: 3.0e-4
  buffer_size: 200000
  batch_size: 256
  gamma: 0.99
  learning_starts: 5000
  train_freq: 1
  gradient_steps: 2
  policy_kwargs: {net_arch: [64, 64]}
  normalize: true
  n_envs: 16
  total_timesteps: 100000
  env_kwargs: *protocol_env
  eval_cycles: *protocol_test
  validation_cycles: *protocol_validation
  eval_freq: 25000
  checkpoint_freq: 25000
