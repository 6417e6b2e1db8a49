# @package _global_
# GPS-goal adaptation (paper): replace the goal encoder with the latent+MLP GPS adapter and train the whole
# model with cosine + warmup to 1e-4. The adapter alone on the frozen backbone: task=gps_frozen. Adapter first,
# then the whole model: optim.adapter_only_steps=<N> (set task.family / task.label to name such a variant).
task:
  name: gps_adapt
  family: ViNT  # the paper-table row this recipe's runs belong to
  label: ViNT (pretrained) + GPS adapter
  kind: train
  goal: position
  init: pretrained
  freeze: []
optim:
  lr: 1e-4
  schedule: cosine
  warmup_epochs: 0.5
trainer:
  max_epochs: 3
  limit_val_batches: 10
