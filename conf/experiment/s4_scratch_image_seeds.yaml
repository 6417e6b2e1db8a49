# @package _global_
# Session 4: seeds 1 and 2 of the image baseline, scratch on image goals, 0.02 h
# (outputs/study4/seeds/scratch_image_s<seed>).
defaults:
  - /study/s3_train
  - override /task: scratch
data:
  hours: 0.02
hydra:
  sweep:
    dir: outputs/study4
    subdir: seeds/scratch_image_s${seed}
  sweeper:
    params:
      seed: 1,2
