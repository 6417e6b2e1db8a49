# @package _global_
# The same architecture trained from random initialisation on the target data only (the paper's baseline).
# The goal modality follows task.goal / adapter.name (image by default; gps: task.goal=position adapter.name=gps).
task:
  name: scratch
  kind: train
  goal: image
  init: scratch
  freeze: []
adapter:
  name: image
optim:
  lr: 5e-4
  schedule: cosine
  warmup_epochs: 0.5
trainer:
  max_epochs: 3
  limit_val_batches: 10
