# @package _global_
# Session 5: s5_gps_frozen_lr3e-3 with 4 target trajectories (data.hours 0.06), seeds 0-2
# (outputs/study5/gps_frozen_lr3e-3_4traj_s<seed>).
defaults:
  - s5_gps_frozen_lr3e-3
data:
  hours: 0.06
hydra:
  sweep:
    subdir: gps_frozen_lr3e-3_4traj_s${seed}
  sweeper:
    params:
      seed: 0,1,2
