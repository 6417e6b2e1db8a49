# @package _global_
# Session 5: s5_scratch_gps_1traj with 2 target trajectories (data.hours 0.02), seed 3 (seeds 0-2 of that row
# are session 2's) (outputs/study5/scratch_gps_s3).
defaults:
  - s5_scratch_gps_1traj
data:
  hours: 0.02
hydra:
  sweep:
    subdir: scratch_gps_s${seed}
  sweeper:
    params:
      seed: "3"
