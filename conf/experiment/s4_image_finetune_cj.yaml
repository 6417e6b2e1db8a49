# @package _global_
# Session 4: s3_image_finetune (whole-model fine-tuning on image goals, 0.02 h, seed 0) on the colour-jittered
# backbone (outputs/study4/image_finetune_cj_s0).
defaults:
  - s3_image_finetune
backbone:
  checkpoint: outputs/study4/pretrain_cj/model.pt
hydra:
  sweep:
    dir: outputs/study4
    subdir: image_finetune_cj_s${seed}
