# @package _global_
# Session 5: seed 2 of s3_gps_frozen_4000steps (the frozen-backbone GPS adapter, lr 1e-3, 4,000 steps)
# (outputs/study5/gps_frozen_4000steps_s2).
defaults:
  - s3_gps_frozen_4000steps
hydra:
  sweep:
    dir: outputs/study5
  sweeper:
    params:
      seed: "2"
