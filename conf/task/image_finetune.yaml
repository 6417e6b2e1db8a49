# @package _global_
# Fine-tune all weights of the pretrained backbone on target-town image goals: the paper's recipe
# (AdamW, constant lr 1e-4, no warmup, no prior data).
task:
  name: image_finetune
  family: ViNT
  label: ViNT (pretrained)
  kind: train
  goal: image
  init: pretrained
  freeze: []
optim:
  lr: 1e-4
  schedule: constant
  warmup_epochs: 0
trainer:
  max_epochs: 3
  limit_val_batches: 10
