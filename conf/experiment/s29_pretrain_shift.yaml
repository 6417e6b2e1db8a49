# @package _global_
# Session 29 (issue 18): the shipped backbone (vint_source80) trained on for 3,000 steps on the three generated
# families with the lateral shift (task=pretrain_shift). ~55 min on one core of the 2-core CPU; resume with
# task.resume=auto. Chosen against the shipped backbone on the val town (zero-shot, offset probe, adapted rows).
# Since session 31 the default backbone is what this and s30_pretrain_shift_tau made (vint_source120): to remake
# it, start from vint_source80 (scripts/reproduce.sh restores it from git history into outputs/s29/vint_source80.pt
# and passes backbone.checkpoint=).
#   python -m vint_adapt -m +experiment=s29_pretrain_shift
defaults:
  - override /task: pretrain_shift
logger:
  wandb: false
trainer:
  enable_progress_bar: false
hydra:
  sweep:
    dir: outputs/s29
    subdir: pretrain_shift
