# @package _global_
# Selecting the GPS adapter's lr on the frozen shipped backbone, 4 target trajectories, seed 0, on val
# (outputs/s8/select/gps_frozen_lr<lr>). The winner is the demo's recipe (scripts/demo.sh).
defaults:
  - /study/s8_adapt
  - override /task: gps_frozen
hydra:
  sweep:
    dir: outputs/s8/select
    subdir: gps_frozen_lr${optim.lr}
  sweeper:
    params:
      optim.lr: 1e-3,3e-3,1e-2
# the position goals of the time (session 15 moved the default to 0.75-1.25 s, given 1.0 s ahead)
task:
  goal_options: {min_horizon_s: 1.25, max_horizon_s: 1.75, lead_s: 1.5}
