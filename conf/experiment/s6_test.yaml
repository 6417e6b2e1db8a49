# @package _global_
# Session 6: the final models, once each, in the held-out test town with 50 episodes
# (outputs/s6/eval_test/<model folder name>); s6_test_references runs the reference policies there.
defaults:
  - override /task: evaluate
  - override /env: test
eval:
  episodes: 50
logger:
  wandb: false
hydra:
  sweep:
    dir: outputs/s6/eval_test
    subdir: ${basename:${checkpoint}}
  sweeper:
    params:
      checkpoint: outputs/s6/scratch_gps_4traj_s0,outputs/s6/scratch_gps_4traj_s1,outputs/s6/scratch_gps_4traj_s2,outputs/s6/scratch_routing_4traj_s0,outputs/s6/scratch_image_4traj_s0
