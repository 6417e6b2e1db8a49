# @package _global_
# Session 3, equal compute instead of equal steps: the GPS adapter on the frozen backbone (cached features, lr
# 1e-3) for 4,000 steps, 0.02 h, seeds 0 and 1 (outputs/study3/gps_frozen_4000steps_s<seed>).
# s4_gps_frozen_cj_4000steps and s5_gps_frozen_4000steps: the jittered backbone, and seed 2.
defaults:
  - /study/s3_train
  - override /task: gps_adapt
task:
  freeze: [backbone]
optim:
  lr: 1e-3
data:
  hours: 0.02
trainer:
  max_steps: 4000
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study3
    subdir: gps_frozen_4000steps_s${seed}
  sweeper:
    params:
      seed: 0,1
