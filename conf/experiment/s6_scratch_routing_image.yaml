# @package _global_
# Session 6: routing commands and image goals from scratch, same data and budget, seed 0
# (outputs/s6/scratch_{routing,image}_4traj_s0).
defaults:
  - /study/s6_train
hydra:
  sweep:
    dir: outputs/s6
    subdir: scratch_${task.goal}_4traj_s${seed}
  sweeper:
    params:
      task.goal: routing,image
      seed: "0"
