# @package _global_
# Session 5: s5_gps_lpft on the colour-jittered backbone, seed 0 (outputs/study5/gps_lpft_cj_s0).
defaults:
  - s5_gps_lpft
backbone:
  checkpoint: outputs/study4/pretrain_cj/model.pt
hydra:
  sweep:
    subdir: gps_lpft_cj_s${seed}
  sweeper:
    params:
      seed: "0"
