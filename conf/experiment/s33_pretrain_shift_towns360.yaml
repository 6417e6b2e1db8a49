# @package _global_
# Session 33 (issue 18, zero-shot): session 32's 240-town stage (+experiment=s32_pretrain_shift_towns240, exported
# as vint_source240) trained on for 3,000 more steps on half as many towns again: generated, bright and tinted
# 0-119, 360 towns x 0.125 h = 45 h (the 120 towns of 80-119 are new layouts and looks, every one outside the
# held-out look), the same objective, shift and 0.3 s return. Why: the 240-town stage (120 new towns) lifted val
# zero-shot 0.606 -> 0.857 where a stage on the same 120 towns lost (0.446): new looks are the lever.
# ~22 min of collection, then ~35-50 min on one core; resume with task.resume=auto.
#   python -m vint_adapt -m +experiment=s33_pretrain_shift_towns360
defaults:
  - override /task: pretrain_shift
backbone:
  checkpoint: outputs/s32/pretrain_shift_towns240/model.pt
data:
  towns: [generated:0-119, bright:0-119, tinted:0-119]
  lateral_shift_recovery_s: 0.3
logger:
  wandb: false
trainer:
  enable_progress_bar: false
hydra:
  sweep:
    dir: outputs/s33
    subdir: pretrain_shift_towns360
