# @package _global_
# Session 5: the GPS adapter on the frozen plain backbone at lr 3e-3 (800 steps), 0.02 h (2 trajectories), seeds
# 0-4 (outputs/study5/gps_frozen_lr3e-3_s<seed>). s5_gps_frozen_lr3e-3_1traj / _4traj: 1 and 4 trajectories.
defaults:
  - /study/s3_train
  - override /task: gps_adapt
task:
  freeze: [backbone]
optim:
  lr: 3e-3
data:
  hours: 0.02
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study5
    subdir: gps_frozen_lr3e-3_s${seed}
  sweeper:
    params:
      seed: 0,1,2,3,4
