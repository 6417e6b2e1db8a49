# @package _global_
# Session 5: linear probing then fine-tuning of the whole model: the GPS adapter alone for 400 steps (lr 3e-3),
# then everything (lr 2e-4), 0.02 h, seeds 0 and 1 (outputs/study5/gps_lpft_s<seed>).
# s5_gps_lpft_4traj / _cj: 4 trajectories, and the colour-jittered backbone.
defaults:
  - /study/s3_train
  - override /task: gps_adapt
optim:
  lr: 2e-4
  adapter_lr: 3e-3
  adapter_only_steps: 400
data:
  hours: 0.02
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study5
    subdir: gps_lpft_s${seed}
  sweeper:
    params:
      seed: 0,1
