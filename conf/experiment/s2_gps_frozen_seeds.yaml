# @package _global_
# Session 2: seeds 1 and 2 of the frozen-backbone GPS adapter at 0.02 h (outputs/study2/gps_frozen_0.02h_s<seed>).
defaults:
  - s2_gps_frozen
hydra:
  sweeper:
    params:
      data.hours: "0.02"
      seed: 1,2
