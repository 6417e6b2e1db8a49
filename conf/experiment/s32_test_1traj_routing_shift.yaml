# @package _global_
# Session 32 (issue 18, the routing gap at 1 trajectory): routing commands with 1 target trajectory
# (data.hours=0.01) and data.lateral_shift=0.5 (chosen on val at 4, +experiment=s28_val_routing_shift), the shipped
# backbone (vint_source120) fine-tuned whole (command_adapt) against scratch with the same shift, data, steps and
# seeds (0-2); each final model once in the held-out test town with 50 episodes, on the episodes of the earlier
# 1-trajectory routing rows (session 23's, without the shift and on vint_source80: 0.752 against scratch 0.612).
# Scratch first: its rows do not depend on the backbone.
# outputs/s32/test/<task>_routing_shift<p>_h0.01_s<seed>.
#   python -m vint_adapt -m +experiment=s32_test_1traj_routing_shift
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: command_adapt
task:
  goal: routing
backbone:
  checkpoint: vint_adapt/weights/vint_source120.pt  # the backbone it ran on (session 31's ship script exports it)
data:
  lateral_shift: 0.5
hydra:
  sweep:
    dir: outputs/s32/test
    subdir: ${task.name}_${task.goal}_shift${data.lateral_shift}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: scratch,command_adapt
      data.hours: 0.01
      seed: 0,1,2
