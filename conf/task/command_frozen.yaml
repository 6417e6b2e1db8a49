# @package _global_
# The routing-command adapter alone on the frozen pretrained backbone (features cached once).
defaults:
  - command_adapt
  - _self_
task:
  name: command_frozen
  family: ViNT (frozen backbone)
  label: ViNT (frozen backbone) + routing adapter
  freeze: [backbone]
optim:
  lr: 3e-3
