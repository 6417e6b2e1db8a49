# @package _global_
# Session 4: s3_gps_frozen_4000steps (the frozen-backbone GPS adapter for 4,000 steps) on the colour-jittered
# backbone, seed 0 (outputs/study4/gps_frozen_cj_4000steps_s0).
defaults:
  - s3_gps_frozen_4000steps
backbone:
  checkpoint: outputs/study4/pretrain_cj/model.pt
hydra:
  sweep:
    dir: outputs/study4
    subdir: gps_frozen_cj_4000steps_s${seed}
  sweeper:
    params:
      seed: "0"
