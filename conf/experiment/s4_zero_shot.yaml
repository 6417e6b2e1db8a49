# @package _global_
# Session 4: the two pretrained backbones driven zero-shot with image goals, 30 test-town episodes
# (outputs/study4/eval/<pretrain folder>_image: pretrain_cj_image, and pretrain_image for the plain one).
defaults:
  - override /task: evaluate
  - override /env: test
eval:
  episodes: 30
logger:
  wandb: false
hydra:
  sweep:
    dir: outputs/study4/eval
    subdir: ${basename:${checkpoint}}_image
  sweeper:
    params:
      checkpoint: outputs/study4/pretrain_cj,outputs/study2/pretrain
