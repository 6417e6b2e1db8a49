# @package _global_
# Session 33 (issue 18, shipping): session 31's GPS rows (+experiment=s31_test_source120_gps: gps_frozen_encoder,
# 4 target trajectories, seeds 0-2) adapted from vint_source240 (session 32's shifted stage on 240 towns, exported
# by results/session33/ship.sh; val, seed 0: 0.984 against vint_source120's 0.985). Each final model once in the
# held-out test town with 50 episodes, on the episodes of the earlier rows; scratch needs no new rows
# (outputs/s16/test_gps/scratch_*). outputs/s33/test/source240_<task>_h<hours>_s<seed>.
#   python -m vint_adapt -m +experiment=s33_test_source240_gps
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: gps_frozen_encoder
backbone:
  checkpoint: vint_adapt/weights/vint_source240.pt
hydra:
  sweep:
    dir: outputs/s33/test
    subdir: source240_${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
