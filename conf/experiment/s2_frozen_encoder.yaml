# @package _global_
# Session 2, image goals: ViNT-FE (the pretrained visual encoders frozen), 0.02 h and 0.06 h
# (outputs/study2/frozen_encoder_<hours>h_s0).
defaults:
  - /study/s2_train
  - override /task: frozen_encoder
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study2
    subdir: frozen_encoder_${data.hours}h_s${seed}
  sweeper:
    params:
      data.hours: 0.02,0.06
