# @package _global_
# Session 6: the forward-facing camera on the same recipe, seed 0 (outputs/s6/scratch_gps_4traj_fwd_s0).
defaults:
  - /study/s6_train
task:
  goal: position
data:
  camera: forward
hydra:
  sweep:
    dir: outputs/s6
    subdir: scratch_gps_4traj_fwd_s${seed}
  sweeper:
    params:
      seed: "0"
