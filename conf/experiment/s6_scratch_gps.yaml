# @package _global_
# Session 6: scratch with GPS goals on 4 target trajectories, seeds 0-2 (outputs/s6/scratch_gps_4traj_s<seed>).
#   python -m vint_adapt -m +experiment=s6_scratch_gps
defaults:
  - /study/s6_train
task:
  goal: position
hydra:
  sweep:
    dir: outputs/s6
    subdir: scratch_gps_4traj_s${seed}
  sweeper:
    params:
      seed: 0,1,2
