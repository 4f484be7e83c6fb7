# The held-out protocol with urban driving in training and validation (hev train --config
# configs/ppo_protocol_urban.yml, or the sweep configs/sweep_urban.yml). ppo_protocol.yml's PPO
# settings with the design that learns (equivalence_factor); only the cycles differ:
#   training:   stop_and_go, fresh random mixed (synthetic) and fresh random urban cycles (urban):
#               the mixed draws are mostly highway (66 km/h, 0.17 stops/km on average), far from the
#               city schedules (UDDS: 31.5 km/h, 1.4 stops/km), on which the first protocol's
#               policies were weakest (hev_env.cycles.synthetic)
#   validation: ppo_protocol.yml's six mixed cycles and four urban ones, fixed by their seeds
#   test:       ftp75, udds, hwfet, wltc, nedc, as before (none overlaps a training or validation cycle)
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
  total_timesteps: 500000
  env_kwargs:
    cycle: random
    training_cycles: [stop_and_go, synthetic, synthetic, urban, urban]
    reward_weights: {battery: 0.85, soc: 400.0, regen_reserve: 0.45}
    randomize: {soc_initial: [0.5, 0.7], mass_fraction: [-0.05, 0.05], speed_scale: [0.9, 1.1]}
    action_mode: equivalence_factor
  eval_cycles: [ftp75, udds, hwfet, wltc, nedc]
  validation_cycles: ["synthetic:1001", "synthetic:1002", "synthetic:1003", "synthetic:1004", "synthetic:1005",
                      "synthetic:1006", "urban:1001", "urban:1002", "urban:1003", "urban:1004"]
  eval_freq: 50000
  checkpoint_freq: 50000
