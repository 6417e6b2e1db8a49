# @package _global_
# Session 29 (issue 18, images and in-lane): the image-goal recipe with the lateral shift (p = 0.5) and the quicker
# return chosen on val (data.lateral_shift_recovery_s 0.3 against 0.5: +experiment=s29_val_image_recovery, seeds
# 0-1: success 0.916 -> 0.939, in-lane 0.566 -> 0.670), the shipped backbone fine-tuned whole (image_finetune)
# against scratch with the same settings, target data (4 trajectories), steps and seeds (0-2); each final model
# once in the held-out test town with 50 episodes, on the episodes of session 28's image rows
# (outputs/s29/test/<task>_image_act1-4_shift0.5_tau<s>_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s29_test_image_tau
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
    dir: outputs/s29/test
    subdir: ${task.name}_${task.goal}_act1-4_shift${data.lateral_shift}_tau${data.lateral_shift_recovery_s}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: image_finetune,scratch
      data.hours: 0.06
      seed: 0,1,2
