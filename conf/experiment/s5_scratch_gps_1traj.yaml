# @package _global_
# Session 5: scratch with GPS goals on 1 target trajectory (data.hours 0.01), seeds 0-2
# (outputs/study5/scratch_gps_1traj_s<seed>). s5_scratch_gps_4traj / s5_scratch_gps: 4 and 2 trajectories.
defaults:
  - /study/s3_train
  - override /task: scratch
task:
  goal: position
adapter:
  name: gps
data:
  hours: 0.01
hydra:
  sweep:
    dir: outputs/study5
    subdir: scratch_gps_1traj_s${seed}
  sweeper:
    params:
      seed: 0,1,2
