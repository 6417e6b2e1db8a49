# @package _global_
# Session 31 (issue 18, shipping): the routing rows of +experiment=s28_test_routing_shift (command_adapt, lateral
# shift 0.5, 4 target trajectories, seeds 0-2) adapted from vint_source120 (session 30's continued pretraining,
# exported; val, seed 0: 0.901 against vint_source80's 0.900: results/session31/val_backbone.sh). Each final model
# once in the held-out test town with 50 episodes, on the episodes of session 28's rows; scratch needs no new rows
# (no backbone; the same data, steps, seeds and episodes: outputs/s28/test/scratch_routing_*).
# outputs/s31/test/source120_<task>_<goal>_shift<p>_h0.06_s<seed>.
#   python -m vint_adapt -m +experiment=s31_test_source120_routing
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: command_adapt
task:
  goal: routing
backbone:
  checkpoint: vint_adapt/weights/vint_source120.pt
data:
  lateral_shift: 0.5
hydra:
  sweep:
    dir: outputs/s31/test
    subdir: source120_${task.name}_${task.goal}_shift${data.lateral_shift}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
