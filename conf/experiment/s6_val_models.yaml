# @package _global_
# Session 6: every trained model on val under today's settings (outputs/s6/eval_val/<model folder name>).
defaults:
  - /study/s6_eval
hydra:
  sweep:
    dir: outputs/s6/eval_val
    subdir: ${basename:${checkpoint}}
  sweeper:
    params:
      checkpoint: outputs/s6/scratch_gps_4traj_s0,outputs/s6/scratch_gps_4traj_s1,outputs/s6/scratch_gps_4traj_s2,outputs/s6/scratch_gps_4traj_fwd_s0,outputs/s6/scratch_routing_4traj_s0,outputs/s6/scratch_image_4traj_s0
