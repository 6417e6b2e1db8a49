# @package _global_
# Session 22 (issue 18, targets): routing with 1 target trajectory (data.hours=0.01 of the study's pool), the
# recipe chosen on val (command_frozen_encoder, on the shipped backbone) against scratch on the same data, steps
# and seeds (0-2), each final model once in the held-out test town with 50 episodes, on the episodes of the
# 4-trajectory rows (outputs/s22/test/<task>_routing_h0.01_s<seed>; results/session22/test_1traj.sh runs it seed by seed).
#   python -m vint_adapt -m +experiment=s22_test_1traj
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: command_frozen_encoder
task:
  goal: routing  # for task=scratch too, whose recipe defaults to image goals
hydra:
  sweep:
    dir: outputs/s22/test
    subdir: ${task.name}_${task.goal}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: command_frozen_encoder,scratch
      data.hours: 0.01
      seed: 0,1,2
