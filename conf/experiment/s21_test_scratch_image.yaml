# @package _global_
# Session 21 (issue 18, targets): scratch with image goals, the comparison for session 20's image test rows
# (+experiment=s20_test_image), with the same image-goal settings (actions trained for goals 1-4 frames ahead,
# distance classes up to 8, the goal given 0.75 s ahead), target data (4 trajectories), steps and seeds (0-2);
# each final model once in the test town with 50 episodes (outputs/s21/test/scratch_image_act1-4_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s21_test_scratch_image
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: scratch
task:
  goal: image
hydra:
  sweep:
    dir: outputs/s21/test
    subdir: ${task.name}_${task.goal}_act1-4_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
