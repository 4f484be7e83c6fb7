# The configuration of the shipped PPO policy (agents/policies/ppo_escape_hybrid_2005):
#   hev train --algo ppo --config configs/ppo_shipped.yml --seed 0 --out runs/ppo_shipped
# Trained on udds and stop_and_go with randomised initial SOC, mass and speed trace; evaluated on
# the cycles it did not train on (hwfet, ftp75). On the 2-core machine of this project the run
# takes about 40 minutes.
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
  total_timesteps: 600000
  env_kwargs:
    cycle: random
    training_cycles: [udds, stop_and_go]
    randomize: {soc_initial: [0.5, 0.7], mass_fraction: [-0.05, 0.05], speed_scale: [0.9, 1.1]}
  eval_cycles: [hwfet, ftp75]
  eval_freq: 50000
  checkpoint_freq: 20000
