# @package _global_
# Pretraining from scratch on the source towns: the foundation backbone of the demo (the released ViNT
# weights cannot be downloaded here). Image goals with negatives, AdamW 5e-4, cosine with warmup.
# Paper scale: data.pool_hours=2 trainer.max_epochs=30 optim.warmup_epochs=4
task:
  name: pretrain
  kind: train
  goal: image
  init: scratch
  freeze: []
  evaluate_after: false
adapter:
  name: image
data:
  towns: [source_grid, source_curvy, source_wide]
  pool_hours: 0.04
optim:
  lr: 5e-4
  schedule: cosine
  warmup_epochs: 0.5
trainer:
  max_epochs: 3
  limit_val_batches: 10
