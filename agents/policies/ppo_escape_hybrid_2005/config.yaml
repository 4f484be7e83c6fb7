policy: MlpPolicy
n_steps: 1024
batch_size: 256
n_epochs: 10
learning_rate: 0.0003
gamma: 0.995
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
policy_kwargs:
  net_arch:
  - 64
  - 64
normalize: true
n_envs: 2
total_timesteps: 600000
env_kwargs:
  cycle: random
  training_cycles:
  - udds
  - stop_and_go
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
eval_cycles:
- hwfet
- ftp75
eval_freq: 50000
checkpoint_freq: 20000
algo: ppo
seed: 0
