# The fast training setting (docs/performance.md): the default recipe with
#  - the epoch's evaluation and selection episodes in a worker process, on a snapshot of the epoch's
#    learner, while the next epoch trains (the same rows and best.pt as in-line evaluation);
#  - four times larger batches, four times less often (the same transitions sampled per env step).
# python -m drl_nav train --agent gru_td3 --config config/fast.yaml --out runs/gru_td3_fast
agent:
  batch_size: 256
  train_every: 4
trainer:
  async_evaluation: true
