# @package _global_
# Session 2, image goals: scratch on the same 0.02 h (outputs/study2/scratch_image_0.02h_s0).
defaults:
  - /study/s2_train
  - override /task: scratch
data:
  hours: 0.02
hydra:
  sweep:
    dir: outputs/study2
    subdir: scratch_image_${data.hours}h_s${seed}
