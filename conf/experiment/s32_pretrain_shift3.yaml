# @package _global_
# Session 32 (issue 18, zero-shot): a third 3,000-step stage of the shifted pretraining, on from session 30's
# stage (+experiment=s30_pretrain_shift_tau, outputs/s30/pretrain_shift_tau/model.pt, exported as the shipped
# vint_source120), with the same objective, data and 0.3 s return. Why: each earlier 3,000-step stage lifted val
# zero-shot (0.308 -> 0.364 -> 0.606) and test zero-shot (0.497) is still under issue 18's 0.6. ~30 min on one
# core of the 2-core CPU; resume with task.resume=auto. Compared on the val town: results/session32/val_backbone.sh.
#   python -m vint_adapt -m +experiment=s32_pretrain_shift3
defaults:
  - override /task: pretrain_shift
backbone:
  checkpoint: outputs/s30/pretrain_shift_tau/model.pt
data:
  lateral_shift_recovery_s: 0.3
logger:
  wandb: false
trainer:
  enable_progress_bar: false
hydra:
  sweep:
    dir: outputs/s32
    subdir: pretrain_shift3
