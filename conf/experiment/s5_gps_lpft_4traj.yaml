# @package _global_
# Session 5: s5_gps_lpft with 4 target trajectories (data.hours 0.06), seed 0 (outputs/study5/gps_lpft_4traj_s0).
defaults:
  - s5_gps_lpft
data:
  hours: 0.06
hydra:
  sweep:
    subdir: gps_lpft_4traj_s${seed}
  sweeper:
    params:
      seed: "0"
