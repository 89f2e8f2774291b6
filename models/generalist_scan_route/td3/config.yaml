agent:
  agent: td3
  history_length: 16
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
  buffer_size: 300000
  start_steps: 2000
  expl_noise_start: 0.2
  expl_noise_end: 0.05
  expl_noise_decay_steps: 200000
  actor_preactivation_penalty: 0.0
  train_every: 2
  updates_per_train: 1
trainer:
  epochs: 100
  steps_per_epoch: 10000
  eval_episodes: 20
  seed: 2
  eval_seed: 1000000
  select_episodes: 30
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
  turn_change_penalty: 0.0
  mover_penalty: 0.0
  mover_horizon: 2.0
  mover_clearance: 0.3
  noise_free_episodes: 0.0
  stall_steps: 0
  stall_penalty: 20.0
  save_replay: true
  init_from: ''
  async_evaluation: true
world: mix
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
commit: 5068def69d87ead33c3571a883404c89ac38fc7b
global_path:
  lookahead: 2.0
  cell: 0.1
  max_cells: 100000
  clearance: 0.6
  clearance_cost: 3.0
  obstacle_range: 4.0
  route_distance: false
  replan_period: 10
  line_of_sight: false
  use_map: false
  unknown_margin: 8.0
worlds:
  families:
    office:
      weight: 1.0
      size_range:
      - 8.0
      - 20.0
      resolution: 0.05
      wall_thickness: 0.12
      goal_distance_fraction: 0.35
      min_goal_distance: 2.0
      steps_per_m: 30.0
      min_reachable_share: 0.6
      min_free_share: 0.1
      movers:
        count: 2
        shape: mixed
        radius_range:
        - 0.15
        - 0.3
        size_range:
        - 0.3
        - 0.6
        speed_range:
        - 0.1
        - 0.5
        motion: mixed
        region: null
        heading_range: null
        patrol_points: 2
        patrol_loop: false
        turn_rate_max: 1.0
        turn_noise: 2.0
        speed_noise: 0.3
        clearance: 0.5
        spacing: 0.2
        robot_gap: null
      corridor_width_range:
      - 1.2
      - 2.2
      room_width_range:
      - 2.5
      - 5.0
      room_depth_range:
      - 2.5
      - 5.0
      door_width_range:
      - 0.8
      - 1.5
      second_door_probability: 0.3
      spine_probability: 0.5
      furniture_per_room_range:
      - 0
      - 3
      furniture_size_range:
      - 0.4
      - 1.2
    corridors:
      weight: 1.0
      size_range:
      - 8.0
      - 20.0
      resolution: 0.05
      wall_thickness: 0.15
      goal_distance_fraction: 0.35
      min_goal_distance: 2.0
      steps_per_m: 30.0
      min_reachable_share: 0.6
      min_free_share: 0.1
      movers:
        count: 0
        shape: mixed
        radius_range:
        - 0.15
        - 0.3
        size_range:
        - 0.3
        - 0.6
        speed_range:
        - 0.1
        - 0.5
        motion: bounce
        region: null
        heading_range: null
        patrol_points: 2
        patrol_loop: false
        turn_rate_max: 1.0
        turn_noise: 2.0
        speed_noise: 0.3
        clearance: 0.5
        spacing: 0.2
        robot_gap: null
      width_range:
      - 1.0
      - 2.5
      node_spacing_range:
      - 3.0
      - 5.0
      node_share_range:
      - 0.5
      - 0.9
      loop_probability: 0.15
      stub_probability: 0.15
      stub_length_range:
      - 1.0
      - 2.5
      pocket_probability: 0.3
      pocket_width_range:
      - 0.8
      - 1.5
      pocket_depth_range:
      - 0.6
      - 1.5
    maze:
      weight: 1.0
      size_range:
      - 8.0
      - 20.0
      resolution: 0.05
      wall_thickness: 0.15
      goal_distance_fraction: 0.35
      min_goal_distance: 2.0
      steps_per_m: 40.0
      min_reachable_share: 0.6
      min_free_share: 0.1
      movers:
        count: 0
        shape: mixed
        radius_range:
        - 0.15
        - 0.3
        size_range:
        - 0.3
        - 0.6
        speed_range:
        - 0.1
        - 0.5
        motion: bounce
        region: null
        heading_range: null
        patrol_points: 2
        patrol_loop: false
        turn_rate_max: 1.0
        turn_noise: 2.0
        speed_noise: 0.3
        clearance: 0.5
        spacing: 0.2
        robot_gap: null
      passage_width_range:
      - 1.2
      - 2.5
      perfect_probability: 0.4
      braid_range:
      - 0.2
      - 0.8
    pillars:
      weight: 1.0
      size_range:
      - 8.0
      - 20.0
      resolution: 0.05
      wall_thickness: 0.15
      goal_distance_fraction: 0.35
      min_goal_distance: 2.0
      steps_per_m: 20.0
      min_reachable_share: 0.6
      min_free_share: 0.1
      movers:
        count: 2
        shape: mixed
        radius_range:
        - 0.15
        - 0.3
        size_range:
        - 0.3
        - 0.6
        speed_range:
        - 0.1
        - 0.6
        motion: mixed
        region: null
        heading_range: null
        patrol_points: 2
        patrol_loop: false
        turn_rate_max: 1.0
        turn_noise: 2.0
        speed_noise: 0.3
        clearance: 0.5
        spacing: 0.2
        robot_gap: null
      density_range:
      - 0.05
      - 0.25
      radius_range:
      - 0.1
      - 0.3
      gap_range:
      - 0.5
      - 1.2
      square_probability: 0.3
      channel_probability: 0.35
      channel_width_range:
      - 1.0
      - 1.8
      channel_count_range:
      - 1
      - 2
      channel_density: 0.8
    open:
      weight: 1.0
      size_range:
      - 8.0
      - 20.0
      resolution: 0.05
      wall_thickness: 0.15
      goal_distance_fraction: 0.35
      min_goal_distance: 2.0
      steps_per_m: 20.0
      min_reachable_share: 0.6
      min_free_share: 0.1
      movers:
        count: 3
        shape: mixed
        radius_range:
        - 0.15
        - 0.3
        size_range:
        - 0.3
        - 0.6
        speed_range:
        - 0.1
        - 0.6
        motion: mixed
        region: null
        heading_range: null
        patrol_points: 2
        patrol_loop: false
        turn_rate_max: 1.0
        turn_noise: 2.0
        speed_noise: 0.3
        clearance: 0.5
        spacing: 0.2
        robot_gap: null
      wall_density_range:
      - 1.0
      - 4.0
      wall_length_range:
      - 1.5
      - 4.0
      block_density_range:
      - 1.0
      - 4.0
      block_size_range:
      - 0.5
      - 1.2
      obstacle_gap: 1.0
      box_density_range:
      - 3.0
      - 6.0
      box_size_range:
      - 0.3
      - 0.8
  paths:
  - train
  - train_movers
  paths_weight: 1.0
  episodes_per_world: 1
commits:
- from_epoch: 1
  commit: 5068def69d87ead33c3571a883404c89ac38fc7b
