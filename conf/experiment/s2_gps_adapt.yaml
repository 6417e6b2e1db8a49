# @package _global_
# Session 2, positions: the GPS adapter and the whole pretrained model trained together (the gps_adapt recipe's
# lr), 0.02 h (outputs/study2/gps_adapt_0.02h_s0).
defaults:
  - /study/s2_train
  - override /task: gps_adapt
data:
  hours: 0.02
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study2
    subdir: gps_adapt_${data.hours}h_s${seed}
