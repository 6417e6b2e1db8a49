# @package _global_
# Session 4: a backbone pretrained like s2_pretrain but with colour augmentation (data.colour_jitter 1.0), into
# outputs/study4/pretrain_cj (the backbone.checkpoint of the *_cj experiments). Run it before them.
defaults:
  - /study/s2_pretrain
data:
  colour_jitter: 1.0
hydra:
  sweep:
    dir: outputs/study4
    subdir: pretrain_cj
