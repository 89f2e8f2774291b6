agent:
  agent: td3
  history_length: 8
  hidden_sizes:
  - 128
  - 128
  gru_hidden: 64
  attention_size: 64
  share_critic_encoder: true
  share_actor_encoder: true
  navigation_features: true
  actor_lr: 0.001
  critic_lr: 0.001
  gamma: 0.99
  tau: 0.005
  policy_noise: 0.2
  noise_clip: 0.5
  policy_delay: 2
  batch_size: 64
  buffer_size: 200000
  start_steps: 2000
  expl_noise_start: 0.2
  expl_noise_end: 0.05
  expl_noise_decay_steps: 100000
  train_every: 1
  updates_per_train: 1
trainer:
  epochs: 100
  steps_per_epoch: 5000
  eval_episodes: 10
  seed: 0
  eval_seed: 1000000
  select_episodes: 50
  select_seed: 2000000
  torch_threads: 1
  flush_denormal: true
  progress: false
  progress_shaping: 10.0
  progress_gamma: 1.0
  running_reward_scale: 0.5
  progress_distance: path
  step_penalty: 0.0
  proximity_penalty: 2.0
  proximity_range: 0.5
  save_replay: true
world: train
env:
  n_sectors: 20
  sector_fov_deg: null
  sector_range_scale: 10.0
  goal_distance_scale: 10.0
  v_max: 1.0
  omega_max: 1.0
  goal_tolerance: 0.1
  laser_collision_range: null
  max_steps: null
  reward:
    goal_reward: 80.0
    collision_reward: -100.0
    linear_weight: 1.0
    angular_weight: 1.0
sim:
  sim_rate: 30.0
  control_period: 0.1
  spawn_margin: 0.1
  max_reset_tries: 1000
  robot:
    radius: 0.25
    v_min: 0.0
    v_max: 1.0
    omega_max: 1.0
    accel_limits: false
    max_lin_accel: 1.5
    max_ang_accel: 3.0
  laser:
    fov_deg: 180.0
    beams: 180
    range_min: 0.05
    range_max: 10.0
    noise_std: 0.0
    dropout: 0.0
env_overrides: {}
commit: 3e758f2b389d22d549d54599d4fef230f4dbd25d
