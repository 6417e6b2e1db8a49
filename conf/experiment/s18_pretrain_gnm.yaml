# @package _global_
# Session 18 (issue 20): GNM pretrained by the shipped backbone's recipe on the same source data and budget
# (task=pretrain_gnm: 40 generated towns x 0.125 h, 9,000 steps); its model.pt is the backbone.checkpoint of
# the GNM adaptation rows (s19_test_gnm). ~1 h on both cores of the 2-core CPU; resume with task.resume=auto.
#   python -m vint_adapt -m +experiment=s18_pretrain_gnm
defaults:
  - override /task: pretrain_gnm
logger:
  wandb: false
trainer:
  enable_progress_bar: false
hydra:
  sweep:
    dir: outputs/s18
    subdir: pretrain_gnm
