# The generalist recipe (config/generalist.yaml) trained along a global route with no map (docs/global_path.md,
# "Without a map"): the state's goal distance and bearing point at a waypoint 2 m along a route planned round
# the walls the laser has seen, exactly as `evaluate --global-path scan` and `global_path:=scan` steer a
# deployed model.  Nothing else differs, and the three agents get it alike:
#   python -m drl_nav train --agent gru_attention_td3 --config config/generalist_scan_route.yaml --seed 0 \
#       --out runs/generalist_scan_route/gru_attention_td3/seed_0 --no-progress --resume
# Its models must be evaluated with `--global-path scan` (evaluate refuses them without it).
# Sections: agent (drl_nav.agents.AgentConfig), trainer (TrainerConfig), worlds (WorldMixConfig),
# global_path (drl_nav.env.global_path.GlobalPathConfig).

agent:
  history_length: 16
  buffer_size: 300000
  expl_noise_decay_steps: 200000
  train_every: 2

trainer:
  epochs: 100
  steps_per_epoch: 10000
  eval_episodes: 20
  select_episodes: 30
  torch_threads: 1
  async_evaluation: true

worlds:
  episodes_per_world: 1
  families:
    office: {weight: 1.0, movers: {count: 2, speed_range: [0.1, 0.5], motion: mixed}}
    corridors: {weight: 1.0}
    maze: {weight: 1.0}
    pillars: {weight: 1.0, movers: {count: 2, speed_range: [0.1, 0.6], motion: mixed}}
    open: {weight: 1.0, movers: {count: 3, speed_range: [0.1, 0.6], motion: mixed}}
  paths: [train, train_movers]
  paths_weight: 1.0

global_path: {use_map: false}
