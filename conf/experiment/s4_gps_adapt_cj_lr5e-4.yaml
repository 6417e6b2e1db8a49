# @package _global_
# Session 4: s3_gps_adapt_lr5e-4 (whole-model GPS adaptation, lr 5e-4, seeds 0-2) on the colour-jittered
# backbone (outputs/study4/gps_adapt_cj_lr5e-4_s<seed>).
defaults:
  - s3_gps_adapt_lr5e-4
backbone:
  checkpoint: outputs/study4/pretrain_cj/model.pt
hydra:
  sweep:
    dir: outputs/study4
    subdir: gps_adapt_cj_lr5e-4_s${seed}
