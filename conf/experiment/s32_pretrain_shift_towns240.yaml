# @package _global_
# Session 32 (issue 18, zero-shot): the second shifted stage (+experiment=s30_pretrain_shift_tau, exported as the
# shipped vint_source120) trained on for 3,000 steps on twice the towns: generated, bright and tinted 0-79, 240
# towns x 0.125 h = 30 h (the 120 towns of 40-79 are new layouts and looks, every one outside the held-out look),
# the same objective, shift and 0.3 s return. Why: a third stage on the same 120 towns
# (+experiment=s32_pretrain_shift3) improved the source-val losses but lost val zero-shot (0.606 -> 0.446, paired
# difference 0.16 +- 0.05 over the 50 episodes): it fits the source looks; more looks, not more steps, is what
# should carry to the held-out one. ~15 min of collection, then ~35 min on one core; resume with task.resume=auto.
#   python -m vint_adapt -m +experiment=s32_pretrain_shift_towns240
defaults:
  - override /task: pretrain_shift
backbone:
  checkpoint: outputs/s30/pretrain_shift_tau/model.pt
data:
  towns: [generated:0-79, bright:0-79, tinted:0-79]
  lateral_shift_recovery_s: 0.3
logger:
  wandb: false
trainer:
  enable_progress_bar: false
hydra:
  sweep:
    dir: outputs/s32
    subdir: pretrain_shift_towns240
