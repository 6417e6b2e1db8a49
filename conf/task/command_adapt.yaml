# @package _global_
# Routing-command adaptation (paper): a learned latent per command (left / right / straight) into the MLP,
# whole model trained with cosine + warmup to 1e-4. The adapter alone on the frozen backbone: task=command_frozen.
task:
  name: command_adapt
  family: ViNT
  label: ViNT (pretrained) + routing adapter
  kind: train
  goal: routing
  init: pretrained
  freeze: []
optim:
  lr: 1e-4
  schedule: cosine
  warmup_epochs: 0.5
trainer:
  max_epochs: 3
  limit_val_batches: 10
