# @package _global_
# Session 31 (issue 18, shipping): the image rows of +experiment=s29_test_image_tau (image_finetune, lateral shift
# 0.5 with the 0.3 s return, 4 target trajectories, seeds 0-2) adapted from vint_source120 (session 30's
# continued pretraining, exported; val: zero-shot 0.606 against vint_source80's 0.308, this recipe 0.963 against
# 0.939 over seeds 0-1: results/session31/val_backbone.sh). Each final model once in the held-out test town with
# 50 episodes, on the episodes of session 29's rows; scratch needs no new rows (no backbone; the same data, steps,
# seeds and episodes: outputs/s29/test/scratch_*). outputs/s31/test/source120_<task>_<goal>_..._s<seed>.
#   python -m vint_adapt -m +experiment=s31_test_source120_image
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: image_finetune
task:
  goal: image
backbone:
  checkpoint: vint_adapt/weights/vint_source120.pt
data:
  lateral_shift: 0.5
  lateral_shift_recovery_s: 0.3
hydra:
  sweep:
    dir: outputs/s31/test
    subdir: source120_${task.name}_${task.goal}_act1-4_shift${data.lateral_shift}_tau${data.lateral_shift_recovery_s}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
