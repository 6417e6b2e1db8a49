# @package _global_
# Session 30 (issue 18, targets at 1 trajectory): image goals with 1 target trajectory (data.hours=0.01), the
# lateral shift (p = 0.5) and its quicker return (data.lateral_shift_recovery_s 0.3), both chosen on val at 4
# trajectories (+experiment=s28_val_image_shift, +experiment=s29_val_image_recovery); the shipped backbone
# fine-tuned whole (image_finetune) against scratch with the same settings, steps and seeds (0-2); each final
# model once in the held-out test town with 50 episodes, on the episodes of the earlier image rows
# (outputs/s30/test/<task>_image_act1-4_shift0.5_tau<s>_h0.01_s<seed>).
#   python -m vint_adapt -m +experiment=s30_test_1traj_image_tau
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: image_finetune
task:
  goal: image
data:
  lateral_shift: 0.5
  lateral_shift_recovery_s: 0.3
hydra:
  sweep:
    dir: outputs/s30/test
    subdir: ${task.name}_${task.goal}_act1-4_shift${data.lateral_shift}_tau${data.lateral_shift_recovery_s}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: image_finetune,scratch
      data.hours: 0.01
      seed: 0,1,2
