# @package _global_
# Session 26 (issue 18, item 6): image goals at 2 target trajectories (data.hours=0.02 of the study's 0.35 h
# pool), the shipped backbone's image recipe (image_finetune, chosen on val at 4 trajectories in session 17) next
# to scratch, with the image rows' goal settings (actions trained for goals 1-4 frames ahead, distance classes up
# to 8, the goal given 0.75 s ahead), 800 steps, each final model once in the held-out test town with 50
# episodes, on the episodes of the 1-, 4- and 16-trajectory rows. Recipes are the 4-trajectory choices. Seeds
# 0-2 (session 27; session 26 ran seed 0).
#   python -m vint_adapt -m +experiment=s26_test_2traj_image
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: scratch
task:
  goal: image
hydra:
  sweep:
    dir: outputs/s26/test
    subdir: ${task.name}_${task.goal}_act1-4_h${data.hours}_s${seed}
  sweeper:
    params:
      task: scratch,image_finetune
      data.hours: 0.02
      seed: 0,1,2
