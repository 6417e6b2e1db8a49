# @package _global_
# Session 25 (issue 20): the paper's GNM row for image goals in the held-out test town (see s25_test_gnm): ViNT's
# image recipe chosen on val (image_finetune, every weight) with the image rows' goal settings (actions trained
# for goals 1-4 frames ahead, distance classes up to 8, the goal given 0.75 s ahead) on the GNM backbone, 4 target
# trajectories, 800 steps, 50 test episodes, seeds 0-2 (session 27; session 26 ran seed 0). Session 19's val row
# (seed 0): 0.698 / 0.376 against ViNT's 0.614.
#   python -m vint_adapt -m +experiment=s25_test_gnm_image
defaults:
  - /study/s8_adapt
  - /study/gnm_backbone
  - /study/image_goal_rows
  - /study/test_town
  - override /task: image_finetune
task:
  family: GNM
hydra:
  sweep:
    dir: outputs/s25/test_gnm
    subdir: gnm_${task.name}_act1-4_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
