# @package _global_
# Session 4: seeds 1 and 2 of the image row, ViNT-FE on the plain backbone, 0.02 h
# (outputs/study4/seeds/frozen_encoder_s<seed>).
defaults:
  - /study/s3_train
  - override /task: frozen_encoder
data:
  hours: 0.02
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study4
    subdir: seeds/frozen_encoder_s${seed}
  sweeper:
    params:
      seed: 1,2
