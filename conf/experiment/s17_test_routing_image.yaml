# @package _global_
# Session 17 (issues 16, 18): the routing and image-goal recipes chosen on val, on the shipped backbone, with 4
# target trajectories (data.hours=0.06 of the study's 0.35 h pool), seeds 0-2, each evaluated once in the
# held-out test town with 50 episodes (outputs/s17/test/<task>_h<hours>_s<seed>).
# Val (seed 0, 4 trajectories, 20 episodes; success / body-in-lane) that chose them:
# - routing: command_frozen_encoder 0.694 / 0.576 (session 14); command_adapt (whole model) 0.717 / 0.581;
#   with data.mirror=0.5 0.480 / 0.523; with goals 0.75-1.25 s 0.601 / 0.602. The frozen-encoder recipe, as cheap
#   as it is and level with the whole-model one, is kept.
# - images: image_finetune 0.727 / 0.323 (goal 1.5 s ahead; 0.668 / 0.359 at 0.75 s); with data.mirror=0.5
#   0.272 / 0.339; with actions trained only for goals 1-4 frames ahead (0.25-1.0 s; data.max_action_distance=5,
#   distance classes up to 8: data.max_dist_cat=8) and the goal given 0.75 s ahead 0.614 / 0.532 (straights
#   0.636 in-lane against 0.377, curves 0.469 against 0.216; off-road 0.55 against 0.35). Chosen for its
#   lane keeping, the metric of issue 16: run with task=image_finetune data.max_dist_cat=8
#   data.max_action_distance=5 eval.goal_horizon_s=0.75 (single runs, hydra.run.dir=outputs/s17/test/
#   image_finetune_act1-4_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s17_test_routing_image   (the routing rows)
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: command_frozen_encoder
hydra:
  sweep:
    dir: outputs/s17/test
    subdir: ${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
