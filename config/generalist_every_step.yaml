# An A/B of the generalist recipe, tried and not adopted (docs/generalist.md, "A/B runs on the recipe"): exactly
# config/generalist.yaml with the paper's one update per env step (train_every 1 instead of 2) over half the
# env steps (50 epochs instead of 100), so the same 500,000 updates and about the same wall time, for every
# agent alike.  Not adopted (GRU-TD3 gained 12 points on the suite, GRU-Attention TD3 1, TD3 lost 6): the
# recipe of the shipped generalists stays config/generalist.yaml.
#   python -m drl_nav train --agent gru_attention_td3 --config config/generalist_every_step.yaml --seed 0 \
#       --out runs/generalist_every_step/gru_attention_td3/seed_0 --no-progress --resume
# Sections: agent (drl_nav.agents.AgentConfig), trainer (TrainerConfig), worlds (drl_nav.env.world_mix.WorldMixConfig).

agent:
  history_length: 16        # 1.6 s of memory (the paper's 8 steps is 0.8 s: too short to leave a room or a dead end)
  buffer_size: 300000       # transitions; the worlds change every episode, so an older transition is still useful
  expl_noise_decay_steps: 200000
  train_every: 1            # one update per env step, as in the paper recipe (the recipe's 2 halves them)

trainer:
  epochs: 50
  steps_per_epoch: 10000    # 500k env steps and 500k updates in all, the recipe's updates
  eval_episodes: 20         # R_epoch and the success_<family> columns, on the mix (fixed seeds)
  select_episodes: 30       # choose best.pt on the mix (fixed seeds of their own)
  torch_threads: 1
  async_evaluation: true    # the epoch's evaluation runs in a worker process while the next epoch trains

# A new world every episode: its family by weight, its seed from the training range (never a validation seed).
# Offices, pillar fields and open ground carry moving obstacles (drl_nav.sim.movers; 0.1-0.6 m/s, each mover
# bouncing, patrolling or random-walking); corridors and mazes stay static, as do half of the paths' worlds.
worlds:
  episodes_per_world: 1
  families:
    office: {weight: 1.0, movers: {count: 2, speed_range: [0.1, 0.5], motion: mixed}}   # doors 0.8-1.5 m
    corridors: {weight: 1.0}    # widths 1.0-2.5 m, dead ends and pockets
    maze: {weight: 1.0}         # passages 1.2-2.5 m, perfect or braided
    pillars: {weight: 1.0, movers: {count: 2, speed_range: [0.1, 0.6], motion: mixed}}  # plain and BARN-like channel fields
    open: {weight: 1.0, movers: {count: 3, speed_range: [0.1, 0.6], motion: mixed}}     # like the train world, 8-20 m
  paths: [train, train_movers]  # the paper's train world and its 4-mover twin stay in the mix
  paths_weight: 1.0
