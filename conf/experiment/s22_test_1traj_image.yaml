# @package _global_
# Session 22 (issue 18, targets): image goals with 1 target trajectory (data.hours=0.01 of the study's pool), the
# recipe chosen on val (image_finetune from the shipped backbone, session 17's goal settings: actions trained for
# goals 1-4 frames ahead, distance classes up to 8, the goal given 0.75 s ahead) against scratch with the same
# settings, data, steps and seeds (0-2); each final model once in the held-out test town with 50 episodes, on
# the episodes of the 4-trajectory rows (outputs/s22/test/<task>_image_act1-4_h0.01_s<seed>;
# results/session22/test_1traj.sh runs it seed by seed).
#   python -m vint_adapt -m +experiment=s22_test_1traj_image
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: image_finetune
task:
  goal: image
hydra:
  sweep:
    dir: outputs/s22/test
    subdir: ${task.name}_${task.goal}_act1-4_h${data.hours}_s${seed}
  sweeper:
    params:
      task: image_finetune,scratch
      data.hours: 0.01
      seed: 0,1,2
