# @package _global_
# GPS-goal adaptation (paper): replace the goal encoder with the latent+MLP GPS adapter and train the whole
# model with cosine + warmup to 1e-4. Adapter only on a frozen backbone: task.freeze=[backbone] optim.lr=3e-3
# (the study's best GPS recipe; at 1e-3 and 800 steps the adapter was still under-trained). Adapter first, then
# the whole model: optim.adapter_only_steps=<N>.
task:
  name: gps_adapt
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
