# The first shipped PPO configuration (agents/hyperparams.yml, configs/ppo_shipped.yml) in
# rl-baselines3-zoo's format, keyed by the env id, for
#   python -m rl_zoo3.train --algo ppo --env hev_env/PowerSplitHEV-v0 --gym-packages hev_env \
#       --conf-file configs/zoo/ppo.yml
# The same hyperparameters and environment; what zoo does not do is `hev train`'s selection of
# the shipped policy on the validation cycles (its best/ folder): zoo evaluates on the training
# environment instead. tests/agents/test_zoo.py checks that this file matches agents/hyperparams.yml.
hev_env/PowerSplitHEV-v0:
  policy: MlpPolicy
  n_timesteps: 1000000
  n_envs: 2
  normalize: true
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  learning_rate: lin_3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.6}
  env_kwargs:
    cycle: random
    training_cycles: [udds, stop_and_go, synthetic, synthetic]
    reward_weights: {battery: 0.85, soc: 400.0, regen_reserve: 0.45}
    randomize: {soc_initial: [0.5, 0.7], mass_fraction: [-0.05, 0.05], speed_scale: [0.9, 1.1]}
