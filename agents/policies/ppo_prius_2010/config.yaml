policy: MlpPolicy
n_steps: 128
batch_size: 256
n_epochs: 10
learning_rate: lin_3.0e-4
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
policy_kwargs:
  net_arch:
  - 64
  - 64
  log_std_init: -1.6
normalize: true
n_envs: 16
total_timesteps: 400000
env_kwargs:
  cycle: random
  training_cycles:
  - stop_and_go
  - synthetic
  - synthetic
  - synthetic
  reward_weights:
    battery: 0.85
    soc: 400.0
    regen_reserve: 0.45
  randomize:
    soc_initial:
    - 0.5
    - 0.7
    mass_fraction:
    - -0.05
    - 0.05
    speed_scale:
    - 0.9
    - 1.1
  vehicle: prius_2010
  power_levels: 96
  action_mode: equivalence_residual
  equivalence_law:
    equivalence_factor: 2.75
    soc_gain: 28.0
    soc_integral_gain: 0.003
    soc_integral_limit: 0.5
    soc_target: 0.6
    regen_reserve: 0.6
    warm_up_feedback: 0.0
    warm_up_release_s: 200.0
eval_cycles:
- ftp75
- udds
- hwfet
- wltc
- nedc
validation_cycles:
- synthetic:1001
- synthetic:1002
- synthetic:1003
- synthetic:1004
- synthetic:1005
- synthetic:1006
eval_freq: 50000
checkpoint_freq: 50000
algo: ppo
seed: 0
