# @package _global_
# Session 35 (issue 18, item 6): the study's 2- and 16-target-trajectory points of the routing rows on the shipped
# vint_source240 (data.hours 0.02 / 0.26; the 1-trajectory point is session 33's), with the 4-trajectory recipe
# chosen on val (command_adapt, lateral shift 0.5; +experiment=s33_test_source240_routing). Each final model once
# in the held-out test town, 50 episodes. Seed-major.
#   python -m vint_adapt -m +experiment=s35_test_source240_routing_points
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
    dir: outputs/s35/test
    subdir: source240_${task.name}_${task.goal}_shift${data.lateral_shift}_h${data.hours}_s${seed}
  sweeper:
    params:
      seed: 0,1,2
      data.hours: 0.02,0.26
