# @package _global_
# Session 31 (issue 18, shipping): the GPS rows of +experiment=s20_test (gps_frozen_encoder, 4 target
# trajectories, seeds 0-2) adapted from vint_source120 (session 30's continued pretraining, exported; val, seed 0:
# 0.985 against vint_source80's 0.984: results/session31/val_backbone.sh). Each final model once in the held-out
# test town with 50 episodes, on the episodes of the earlier GPS rows; scratch needs no new rows (no backbone; the
# same data, steps, seeds and episodes: outputs/s16/test_gps/scratch_*). outputs/s31/test/source120_<task>_h0.06_s<seed>.
#   python -m vint_adapt -m +experiment=s31_test_source120_gps
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: gps_frozen_encoder
backbone:
  checkpoint: vint_adapt/weights/vint_source120.pt
hydra:
  sweep:
    dir: outputs/s31/test
    subdir: source120_${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
