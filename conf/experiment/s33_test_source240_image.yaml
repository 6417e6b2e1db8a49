# @package _global_
# Session 33 (issue 18, shipping): session 31's image rows (+experiment=s31_test_source120_image: image_finetune,
# lateral shift 0.5 with the 0.3 s return, 4 target trajectories, seeds 0-2) adapted from vint_source240 (session
# 32's shifted stage on 240 towns, exported by results/session33/ship.sh; val: zero-shot 0.857 against
# vint_source120's 0.606, this recipe 0.953 against 0.975 at seed 0). Each final model once in the held-out test
# town with 50 episodes, on the episodes of the earlier rows; scratch needs no new rows (outputs/s29/test/scratch_*).
# outputs/s33/test/source240_<task>_<goal>_..._s<seed>.
#   python -m vint_adapt -m +experiment=s33_test_source240_image
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: image_finetune
task:
  goal: image
backbone:
  checkpoint: vint_adapt/weights/vint_source240.pt
data:
  lateral_shift: 0.5
  lateral_shift_recovery_s: 0.3
hydra:
  sweep:
    dir: outputs/s33/test
    subdir: source240_${task.name}_${task.goal}_act1-4_shift${data.lateral_shift}_tau${data.lateral_shift_recovery_s}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
