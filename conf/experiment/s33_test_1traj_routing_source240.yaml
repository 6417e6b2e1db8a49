# @package _global_
# Session 33 (issue 18, the routing gap at 1 trajectory): session 32's 1-trajectory routing rows
# (+experiment=s32_test_1traj_routing_shift: command_adapt, data.lateral_shift=0.5, data.hours=0.01, seeds 0-2) on
# the backbone shipped since session 33 (vint_source240) instead of vint_source120 (0.780 against scratch 0.625).
# Each final model once in the held-out test town with 50 episodes, on the episodes of those rows; scratch needs no
# new rows (outputs/s32/test/scratch_routing_shift0.5_h0.01_s*). outputs/s33/test/source240_<task>_routing_..._s<seed>.
#   python -m vint_adapt -m +experiment=s33_test_1traj_routing_source240
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: command_adapt
task:
  goal: routing
backbone:
  checkpoint: vint_adapt/weights/vint_source240.pt
data:
  lateral_shift: 0.5
hydra:
  sweep:
    dir: outputs/s33/test
    subdir: source240_${task.name}_${task.goal}_shift${data.lateral_shift}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.01
      seed: 0,1,2
