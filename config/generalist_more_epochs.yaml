# The control of config/generalist_mover_term.yaml (docs/moving_obstacles.md, "The mover term"): each shipped
# generalist trained on for 10 epochs (100 k env steps) on the recipe's world mix, exactly as there but with
# the training-only mover term off: what the extra epochs alone do.
#   python -m drl_nav train --agent gru_attention_td3 --config config/generalist_more_epochs.yaml --seed 0 \
#       --out runs/more_epochs/gru_attention_td3/seed_0 --no-progress        # add --resume to continue
# Sections: agent (drl_nav.agents.AgentConfig), trainer (TrainerConfig), worlds (drl_nav.env.world_mix.WorldMixConfig).

agent:
  history_length: 16        # the generalists' 1.6 s
  buffer_size: 300000
  start_steps: 2000         # uniform random actions first: they fill the new replay buffer
  expl_noise_start: 0.1     # the generalists ended at 0.05; a trained policy needs less exploration
  expl_noise_decay_steps: 50000
  train_every: 2

trainer:
  epochs: 10
  steps_per_epoch: 10000
  eval_episodes: 20
  select_episodes: 30
  torch_threads: 1
  async_evaluation: true
  init_from: "generalist/{agent}"   # the shipped generalist of the agent being trained
  mover_penalty: 0.0        # the term off: the control
  mover_horizon: 2.0        # s looked ahead
  mover_clearance: 0.3      # m a mover's approach must keep from the footprint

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
