# @package _global_
# Session 3: the routing baseline, scratch with routing commands, 0.02 h, seed 0
# (outputs/study3/scratch_command_s0). s4_scratch_command_seeds: seeds 1 and 2.
defaults:
  - /study/s3_train
  - override /task: scratch
task:
  goal: routing
adapter:
  name: command
data:
  hours: 0.02
hydra:
  sweep:
    dir: outputs/study3
    subdir: scratch_command_s${seed}
  sweeper:
    params:
      seed: "0"
