# Training among moving obstacles: the paper recipe, unchanged, on the training world with 4 movers
# (worlds/train_movers.yaml: train's layout, start, goal and 5 boxes, plus 4 discs and boxes at
# 0.1-0.6 m/s that bounce, patrol or random-walk; docs/moving_obstacles.md). The world comes from
# --world, as with every recipe:
#   python -m drl_nav train --agent gru_attention_td3 --world train_movers --config config/movers.yaml \
#       --seed 0 --out runs/movers/gru_attention_td3
# Seeds 0, 1 and 2 per agent: docs/moving_obstacles.md, "The paper's recipe among movers". In a world mix
# (config/generalist.yaml), `paths: [train_movers]` with a `paths_weight` puts the same world among the families.
trainer:
  torch_threads: 1          # one core per run: three agents x three seeds run side by side
