# @package _global_
# Session 25 (issue 18, item 6): routing commands at 16 target trajectories (data.hours=0.26 of the study's
# 0.35 h pool): scratch (its own lr, no mirroring, as session 21's 4-trajectory rows) next to the shipped
# backbone's 4-trajectory routing recipe (command_frozen_encoder, session 17), 800 steps, each final model once
# in the held-out test town with 50 episodes, on the episodes of the 1- and 4-trajectory rows.
#   python -m vint_adapt -m +experiment=s25_test_16traj_routing
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: scratch
task:
  goal: routing
hydra:
  sweep:
    dir: outputs/s25/test
    subdir: ${task.name}_${task.goal}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: scratch,command_frozen_encoder
      data.hours: 0.26
      seed: 0
