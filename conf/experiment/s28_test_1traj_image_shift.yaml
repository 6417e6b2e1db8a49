# @package _global_
# Session 28 (issue 18, targets): image goals with 1 target trajectory (data.hours=0.01) and data.lateral_shift=0.5
# (chosen on val at 4, +experiment=s28_val_image_shift), the shipped backbone fine-tuned whole (image_finetune)
# against scratch with the same shift, image-goal settings, steps and seeds (0-2); each final model once in the
# held-out test town with 50 episodes, on the episodes of the earlier image rows (session 22's 1-trajectory rows
# without the shift: 0.55 against scratch 0.19) (outputs/s28/test/<task>_image_act1-4_shift0.5_h0.01_s<seed>).
#   python -m vint_adapt -m +experiment=s28_test_1traj_image_shift
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: image_finetune
task:
  goal: image
data:
  lateral_shift: 0.5
hydra:
  sweep:
    dir: outputs/s28/test
    subdir: ${task.name}_${task.goal}_act1-4_shift${data.lateral_shift}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: image_finetune,scratch
      data.hours: 0.01
      seed: 0,1,2
