# An A/B of the generalist recipe (docs/generalist.md, "A/B runs on the recipe"): exactly config/generalist.yaml
# with a history of 32 steps (3.2 s) instead of 16, for every agent alike.  TD3 sees only the current state
# (its learner's history is 1 step whatever this says), so its runs equal the recipe's and only the recurrent
# agents are trained:
#   python -m drl_nav train --agent gru_attention_td3 --config config/generalist_history32.yaml --seed 0 \
#       --out runs/generalist_history32/gru_attention_td3/seed_0 --no-progress --resume
# Sections: agent (drl_nav.agents.AgentConfig), trainer (TrainerConfig), worlds (drl_nav.env.world_mix.WorldMixConfig).

agent:
  history_length: 32        # 3.2 s of memory (the recipe's 16 is 1.6 s)
  buffer_size: 300000       # transitions; the worlds change every episode, so an older transition is still useful
  expl_noise_decay_steps: 200000
  train_every: 2            # one update every 2 env steps: config/fast.yaml's setting (docs/performance.md)

trainer:
  epochs: 100
  steps_per_epoch: 10000    # 1 M env steps in all; longer epochs amortise the evaluation over more training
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
