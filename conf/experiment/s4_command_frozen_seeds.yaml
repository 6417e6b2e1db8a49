# @package _global_
# Session 4: seeds 1 and 2 of the routing row, the command adapter on the frozen plain backbone (lr 1e-3),
# 0.02 h (outputs/study4/seeds/command_frozen_s<seed>).
defaults:
  - /study/s3_train
  - override /task: command_adapt
task:
  freeze: [backbone]
optim:
  lr: 1e-3
data:
  hours: 0.02
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study4
    subdir: seeds/command_frozen_s${seed}
  sweeper:
    params:
      seed: 1,2
