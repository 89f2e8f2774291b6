# The fast training setting (docs/performance.md): the default recipe with
#  - the epoch's evaluation and selection episodes in a worker process, on a snapshot of the epoch's
#    learner, while the next epoch trains: the same rows and best.pt as in-line evaluation, proven by a test;
#  - one gradient update every 2 env steps instead of every step: half the learner's time, but it learns less
#    per env step (2 seeds x 2 agents at 200k steps: 4-18 points lower in the training world,
#    docs/performance.md); the paper recipe keeps 1.
# python -m drl_nav train --agent gru_td3 --config config/fast.yaml --out runs/gru_td3_fast
agent:
  train_every: 2
trainer:
  async_evaluation: true
