# @package _global_
# Session 19 (issue 18): look-robust continued pretraining, first stage: the shipped backbone trained on the
# generated and bright families (task=pretrain_bright). ~50 min on one core of the 2-core CPU; resume with
# task.resume=auto. Its model.pt is the start of s19_pretrain_tinted and, exported, the backbone shipped since
# session 20 (vint_source80; session 20 re-ran it, 53 min on both cores). It started from the then-shipped
# vint_source40: to remake it now, add backbone.checkpoint=vint_source40.pt (git show
# 95c4123:vint_adapt/weights/vint_source40.pt > vint_source40.pt), or it trains vint_source80 on.
#   python -m vint_adapt -m +experiment=s19_pretrain_bright
defaults:
  - override /task: pretrain_bright
logger:
  wandb: false
trainer:
  enable_progress_bar: false
hydra:
  sweep:
    dir: outputs/s19
    subdir: pretrain_bright
