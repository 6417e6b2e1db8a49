# @package _global_
# Session 2: the plain backbone every later session adapts (outputs/study2/pretrain; its model.pt is the
# backbone.checkpoint of the s2_ to s5_ adaptation experiments). Run it first.
defaults:
  - /study/s2_pretrain
hydra:
  sweep:
    dir: outputs/study2
    subdir: pretrain
