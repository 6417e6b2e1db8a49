# @package _global_
# Session 35 (issue 18, item 6): the study's 1-, 2- and 16-target-trajectory points of the GPS rows on the shipped
# vint_source240 (data.hours 0.01 / 0.02 / 0.26), with the 4-trajectory recipe chosen on val (gps_frozen_encoder;
# session 33's +experiment=s33_test_source240_gps). Each final model once in the held-out test town, 50 episodes.
# Seed-major.
#   python -m vint_adapt -m +experiment=s35_test_source240_gps_points
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: gps_frozen_encoder
backbone:
  checkpoint: vint_adapt/weights/vint_source240.pt
hydra:
  sweep:
    dir: outputs/s35/test
    subdir: source240_${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      seed: 0,1,2
      data.hours: 0.01,0.02,0.26
