# @package _global_
# ViNT-FE: the pretrained visual encoders frozen, the Transformer and heads fine-tuned on image goals.
task:
  name: frozen_encoder
  family: ViNT-FE
  label: ViNT-FE
  kind: train
  goal: image
  init: pretrained
  freeze: [obs_encoder, goal_encoder]
optim:
  lr: 1e-4
  schedule: constant
  warmup_epochs: 0
trainer:
  max_epochs: 3
  limit_val_batches: 10
