# @package _global_
# Session 2, positions: the same model with GPS goals from scratch on the same 0.02 h
# (outputs/study2/scratch_gps_0.02h_s0). s2_scratch_gps_seeds: seeds 1 and 2.
defaults:
  - /study/s2_train
  - override /task: scratch
task:
  goal: position
adapter:
  name: gps
data:
  hours: 0.02
hydra:
  sweep:
    dir: outputs/study2
    subdir: scratch_gps_${data.hours}h_s${seed}
