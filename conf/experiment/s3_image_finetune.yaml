# @package _global_
# Session 3: whole-model fine-tuning on image goals, 0.02 h, seed 0 (outputs/study3/image_finetune_s0).
# s4_image_finetune_cj: the same on the colour-jittered backbone.
defaults:
  - /study/s3_train
  - override /task: image_finetune
data:
  hours: 0.02
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study3
    subdir: image_finetune_s${seed}
  sweeper:
    params:
      seed: "0"
