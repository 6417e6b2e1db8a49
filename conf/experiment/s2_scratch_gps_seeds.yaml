# @package _global_
# Session 2: seeds 1 and 2 of scratch with GPS goals at 0.02 h (outputs/study2/scratch_gps_0.02h_s<seed>).
defaults:
  - s2_scratch_gps
hydra:
  sweeper:
    params:
      seed: 1,2
