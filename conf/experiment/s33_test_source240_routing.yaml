# @package _global_
# Session 33 (issue 18, shipping): session 31's routing rows (+experiment=s31_test_source120_routing: command_adapt,
# lateral shift 0.5, 4 target trajectories, seeds 0-2) adapted from vint_source240 (session 32's shifted stage on
# 240 towns, exported by results/session33/ship.sh; val, seed 0: 0.964 against vint_source120's 0.901). Each final
# model once in the held-out test town with 50 episodes, on the episodes of the earlier rows; scratch needs no new
# rows (outputs/s28/test/scratch_routing_*). outputs/s33/test/source240_<task>_<goal>_shift<p>_h0.06_s<seed>.
#   python -m vint_adapt -m +experiment=s33_test_source240_routing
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
      data.hours: 0.06
      seed: 0,1,2
