# @package _global_
# Session 6: the seed-0 model on val with goals at cruise pace, the sessions 1-5 goal definition that the
# route-pace default replaced (outputs/s6/eval_val/scratch_gps_4traj_s0_cruise_goals).
defaults:
  - /study/s6_eval
  - /eval_probe: cruise_goals
checkpoint: outputs/s6/scratch_gps_4traj_s0
hydra:
  sweep:
    dir: outputs/s6/eval_val
    subdir: scratch_gps_4traj_s0_cruise_goals
