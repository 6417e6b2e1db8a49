# @package _global_
# Session 5: s4_command_frozen_seeds' recipe (the command adapter on the frozen plain backbone, 0.02 h) at lr 3e-3,
# seeds 0-2 (outputs/study5/command_frozen_lr3e-3_s<seed>).
defaults:
  - s4_command_frozen_seeds
optim:
  lr: 3e-3
hydra:
  sweep:
    dir: outputs/study5
    subdir: command_frozen_lr3e-3_s${seed}
  sweeper:
    params:
      seed: 0,1,2
