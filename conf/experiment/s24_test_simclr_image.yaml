# @package _global_
# Session 24 (issue 20): the SimCLR row with image goals in the held-out test town (see s24_test_simclr), with
# the image rows' goal settings (actions trained for goals 1-4 frames ahead, distance classes up to 8, the goal
# given 0.75 s ahead), next to session 20's image_finetune and session 21's scratch rows.
#   python -m vint_adapt -m +experiment=s24_test_simclr_image
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: simclr_init
task:
  goal: image
backbone:
  encoder_init: file:outputs/s24/simclr/encoder.pt
hydra:
  sweep:
    dir: outputs/s24/test
    subdir: ${task.name}_${task.goal}_act1-4_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
