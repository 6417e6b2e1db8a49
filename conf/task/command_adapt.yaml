# @package _global_
# Routing-command adaptation (paper): a learned latent per command (left / right / straight) into the MLP,
# whole model trained with cosine + warmup to 1e-4. Adapter only on a frozen backbone: task.freeze=[backbone].
task:
  name: command_adapt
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
