# @package _global_
# Session 30 (issue 18, zero-shot): session 29's continued pretraining with the lateral shift
# (+experiment=s29_pretrain_shift, outputs/s29/pretrain_shift/model.pt; val zero-shot 0.308 -> 0.364) trained on
# for 3,000 more steps with the quicker return chosen on val for the adapted image recipe
# (data.lateral_shift_recovery_s 0.3). ~30 min on one core of the 2-core CPU; resume with task.resume=auto.
# Compared on the val town (zero-shot image goals, 50 episodes): results/session30/val_backbone.sh.
#   python -m vint_adapt -m +experiment=s30_pretrain_shift_tau
defaults:
  - override /task: pretrain_shift
backbone:
  checkpoint: outputs/s29/pretrain_shift/model.pt
data:
  lateral_shift_recovery_s: 0.3
logger:
  wandb: false
trainer:
  enable_progress_bar: false
hydra:
  sweep:
    dir: outputs/s30
    subdir: pretrain_shift_tau
