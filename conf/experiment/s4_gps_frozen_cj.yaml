# @package _global_
# Session 4: the GPS adapter on the frozen colour-jittered backbone (lr 1e-3, 800 steps), 0.02 h, seeds 0-2
# (outputs/study4/gps_frozen_cj_s<seed>).
defaults:
  - /study/s3_train
  - override /task: gps_adapt
task:
  freeze: [backbone]
optim:
  lr: 1e-3
data:
  hours: 0.02
backbone:
  checkpoint: outputs/study4/pretrain_cj/model.pt
hydra:
  sweep:
    dir: outputs/study4
    subdir: gps_frozen_cj_s${seed}
  sweeper:
    params:
      seed: 0,1,2
