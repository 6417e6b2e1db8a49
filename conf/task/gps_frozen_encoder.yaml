# @package _global_
# The GPS recipe chosen on the val town (session 11): the pretrained observation encoder frozen (its features
# cached once per frame, so no EfficientNet runs in a training step), the Transformer decoder, heads and a new
# GPS adapter trained at lr 5e-4 for 800 steps, the decoder's dormant units revived first (optim.revive_dormant).
# Why not the whole model: the shipped backbone's encoder features carry the car's motion (a linear probe
# explains 47 % of the target waypoints' variance), but its decoder predicts a constant drive, and whole-model
# fine-tuning at lr 1e-4 / 5e-4 reached val success 0.25 / 0.58 against 0.92 here (results/README.md).
defaults:
  - gps_adapt
  - _self_
task:
  name: gps_frozen_encoder
  family: ViNT (frozen encoder)
  label: ViNT (frozen encoder) + GPS adapter
  freeze: [obs_encoder]
optim:
  lr: 5e-4
  revive_dormant: 0.0
trainer:
  max_epochs: 1000
  max_steps: 800
  check_val_every_n_epoch: 10
