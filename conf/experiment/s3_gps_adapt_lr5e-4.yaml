# @package _global_
# Session 3: whole-model GPS adaptation at lr 5e-4, 0.02 h, seeds 0-2 (outputs/study3/gps_adapt_lr5e-4_s<seed>).
# s4_gps_adapt_cj_lr5e-4: the same on the colour-jittered backbone.
defaults:
  - /study/s3_train
  - override /task: gps_adapt
optim:
  lr: 5e-4
data:
  hours: 0.02
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study3
    subdir: gps_adapt_lr5e-4_s${seed}
  sweeper:
    params:
      seed: 0,1,2
