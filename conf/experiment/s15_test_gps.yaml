# @package _global_
# Session 15 (issues 16, 18): the GPS recipe chosen on val (task=gps_frozen_encoder on the shipped backbone) with
# this session's position goals, chosen on val too: drawn 0.75-1.25 s ahead in training and given 1.0 s ahead
# in evaluation (the position task's defaults in session 15, pinned below). 1 and 4 target trajectories (data.hours 0.01 / 0.06 of the
# study's 0.35 h pool), seeds 0-2, each evaluated once in the held-out test town with 50 episodes
# (outputs/s15/test_gps/<task>_h<hours>_s<seed>). Scratch with the same goals: add task=scratch.
#   python -m vint_adapt -m +experiment=s15_test_gps
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: gps_frozen_encoder
task:
  goal: position  # for task=scratch too, whose recipe defaults to image goals
  # the position goals of the time (session 16 moved the default to 0.5-1.0 s, given 0.75 s ahead)
  goal_options: {min_horizon_s: 0.75, max_horizon_s: 1.25, lead_s: 1.0}
hydra:
  sweep:
    dir: outputs/s15/test_gps
    subdir: ${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.01,0.06
      seed: 0,1,2
