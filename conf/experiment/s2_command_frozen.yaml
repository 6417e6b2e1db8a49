# @package _global_
# Session 2, routing commands: the command adapter alone on the frozen pretrained backbone (lr 1e-3), 0.02 h and
# 0.06 h (outputs/study2/command_frozen_<hours>h_s0).
defaults:
  - /study/s2_train
  - override /task: command_adapt
task:
  freeze: [backbone]
optim:
  lr: 1e-3
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study2
    subdir: command_frozen_${data.hours}h_s${seed}
  sweeper:
    params:
      data.hours: 0.02,0.06
