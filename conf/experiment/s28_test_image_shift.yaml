# @package _global_
# Session 28 (issue 18, item 6 and targets): image goals with data.lateral_shift=0.5 (chosen on val,
# +experiment=s28_val_image_shift), the shipped backbone fine-tuned whole (image_finetune) against scratch with the
# same shift, image-goal settings, target data (4 trajectories), steps and seeds (0-2); each final model once in
# the held-out test town with 50 episodes, on the episodes of the earlier image rows
# (outputs/s28/test/<task>_image_act1-4_shift0.5_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s28_test_image_shift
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
      data.hours: 0.06
      seed: 0,1,2
