# @package _global_
# Session 5: s5_gps_frozen_lr3e-3 with 1 target trajectory (data.hours 0.01), seeds 0-2
# (outputs/study5/gps_frozen_lr3e-3_1traj_s<seed>).
defaults:
  - s5_gps_frozen_lr3e-3
data:
  hours: 0.01
hydra:
  sweep:
    subdir: gps_frozen_lr3e-3_1traj_s${seed}
  sweeper:
    params:
      seed: 0,1,2
