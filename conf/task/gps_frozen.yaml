# @package _global_
# The GPS adapter alone on the frozen pretrained backbone (its features cached once, so ~20x the steps per
# second of whole-model training): the study's best GPS recipe in sessions 5 (lr 3e-3, 800 steps).
defaults:
  - gps_adapt
  - _self_
task:
  name: gps_frozen
  family: ViNT (frozen backbone)
  label: ViNT (frozen backbone) + GPS adapter
  freeze: [backbone]
optim:
  lr: 3e-3
