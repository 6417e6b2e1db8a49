# @package _global_
# Session 2, positions: the GPS adapter alone on the frozen pretrained backbone (lr 1e-3), 0.02 h and 0.06 h
# of target data (outputs/study2/gps_frozen_<hours>h_s0). s2_gps_frozen_seeds: seeds 1 and 2 at 0.02 h.
defaults:
  - /study/s2_train
  - override /task: gps_adapt
task:
  freeze: [backbone]
optim:
  lr: 1e-3
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study2
    subdir: gps_frozen_${data.hours}h_s${seed}
  sweeper:
    params:
      data.hours: 0.02,0.06
