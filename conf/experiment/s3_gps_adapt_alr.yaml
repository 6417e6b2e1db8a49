# @package _global_
# Session 3: whole-model GPS adaptation with the adapter at its own lr (optim.adapter_lr 1e-3, the rest at the
# recipe's), 0.02 h, seed 0 (outputs/study3/gps_adapt_alr_s0).
defaults:
  - /study/s3_train
  - override /task: gps_adapt
optim:
  adapter_lr: 1e-3
data:
  hours: 0.02
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study3
    subdir: gps_adapt_alr_s${seed}
  sweeper:
    params:
      seed: "0"
