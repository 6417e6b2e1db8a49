# @package _global_
# The routing counterpart of task=gps_frozen_encoder (the GPS recipe chosen on the val town in session 11): the
# pretrained observation encoder frozen (its features cached once per frame), the Transformer decoder, heads
# and a new routing-command adapter trained at lr 5e-4 for 800 steps, the decoder's dormant units revived first.
# A routing command says only left / right / straight, so the lateral position in the lane must come from the
# camera: this recipe measures how much steering the pretrained encoder's features carry.
defaults:
  - command_adapt
  - _self_
task:
  name: command_frozen_encoder
  family: ViNT (frozen encoder)
  label: ViNT (frozen encoder) + routing adapter
  freeze: [obs_encoder]
optim:
  lr: 5e-4
  revive_dormant: 0.0
trainer:
  max_epochs: 1000
  max_steps: 800
  check_val_every_n_epoch: 10
