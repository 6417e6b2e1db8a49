# @package _global_
# Session 19 (issue 18): look-robust continued pretraining, second stage: s19_pretrain_bright's backbone trained
# on all three generated families (task=pretrain_tinted). ~50 min on one core; resume with task.resume=auto.
#   python -m vint_adapt -m +experiment=s19_pretrain_tinted
defaults:
  - override /task: pretrain_tinted
backbone:
  checkpoint: outputs/s19/pretrain_bright/model.pt
logger:
  wandb: false
trainer:
  enable_progress_bar: false
hydra:
  sweep:
    dir: outputs/s19
    subdir: pretrain_tinted
