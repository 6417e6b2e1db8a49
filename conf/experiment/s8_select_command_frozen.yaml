# @package _global_
# Selecting the routing adapter's lr on the frozen shipped backbone, 4 target trajectories, seed 0, on val
# (outputs/s8/select/command_frozen_lr<lr>).
defaults:
  - /study/s8_adapt
  - override /task: command_frozen
hydra:
  sweep:
    dir: outputs/s8/select
    subdir: command_frozen_lr${optim.lr}
  sweeper:
    params:
      optim.lr: 1e-3,3e-3,1e-2
