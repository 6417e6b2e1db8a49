# @package _global_
# Session 5: s5_scratch_gps_1traj with 4 target trajectories (data.hours 0.06), seeds 0 and 1
# (outputs/study5/scratch_gps_4traj_s<seed>).
defaults:
  - s5_scratch_gps_1traj
data:
  hours: 0.06
hydra:
  sweep:
    subdir: scratch_gps_4traj_s${seed}
  sweeper:
    params:
      seed: 0,1
