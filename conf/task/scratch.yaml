# @package _global_
# The same architecture trained from random initialisation on the target data only (the paper's baseline).
# The goal modality follows task.goal (image by default; task.goal=position: the GPS adapter, routing: commands).
task:
  name: scratch
  family: Scratch
  label: Scratch (${task.goal} goals)
  kind: train
  goal: image
  init: scratch
  freeze: []
optim:
  lr: 5e-4
  schedule: cosine
  warmup_epochs: 0.5
trainer:
  max_epochs: 3
  limit_val_batches: 10
