# @package _global_
# Session 23 (issue 18, targets): routing with 1 target trajectory (data.hours=0.01 of the study's pool) by the
# whole-model recipe chosen on val at that size (command_adapt from the shipped backbone: val seeds 0-1, 20
# episodes, against command_frozen_encoder; results/session23/routing_1traj_val.sh), each final model once in
# the held-out test town with 50 episodes, on the episodes of session 22's 1-trajectory rows, whose scratch row
# (+experiment=s22_test_1traj task=scratch) it is compared with: outputs/s23/test/<task>_routing_h0.01_s<seed>.
#   python -m vint_adapt -m +experiment=s23_test_1traj_routing
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: command_adapt
hydra:
  sweep:
    dir: outputs/s23/test
    subdir: ${task.name}_${task.goal}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.01
      seed: 0,1,2
