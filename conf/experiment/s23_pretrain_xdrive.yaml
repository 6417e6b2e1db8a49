# @package _global_
# Issue 19: the shipped backbone (vint_source80) trained on with cross-drive image goals, so its distance head
# learns places rather than traffic continuity: half the positive goals come from another drive of the source
# town that passed the sample's place (data.cross_drive=0.5; the source towns' drives pass each other's places on
# 56-89 % of their frames). The same objective, towns (generated:0-39 + bright:0-39) and lr as the shipped
# backbone's second stage (task=pretrain_bright), 2,000 steps. Measured by the localisation replay on the val
# map beside the shipped backbone's head (results/session23/xdrive_pretrain.sh). ~35 min on both cores of the
# 2-core CPU; resume with task.resume=auto.
#   python -m vint_adapt -m +experiment=s23_pretrain_xdrive
defaults:
  - override /task: pretrain_bright
task:
  label: Pretraining, continued with cross-drive goals (${task.goal} goals)
data:
  cross_drive: 0.5
trainer:
  max_steps: 2000
  enable_progress_bar: false
logger:
  wandb: false
hydra:
  sweep:
    dir: outputs/s23
    subdir: pretrain_xdrive
