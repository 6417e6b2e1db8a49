# @package _global_
# Continued pretraining for look robustness (issue 18): the shipped backbone trained on, with the same
# objective, on both generated families: its own 40 towns and 40 of the `bright` family (pale grounds under dark
# roads, the ground-road contrast of the held-out towns that the first family never shows;
# vint_adapt/sim/town_generator.py), 0.125 h each, 10 h in all. 3,000 AdamW steps
# of 16 windows, peak lr 1e-4, cosine, short warmup. The held-out rule holds for both families, so zero-shot
# numbers in target / val / test still measure generalisation to an unseen look. Selected on the val town by
# the zero-shot offset probe (python -m vint_adapt.evaluation.offset_probe, docs/sweeps.md).
# Session 19 ran it from vint_source40 (task=pretrain, 9,000 steps on generated:0-39); its result is the backbone
# shipped since session 20 (vint_source80), so from today's default it trains that one on. To remake
# vint_source80, start from vint_source40: backbone.checkpoint=<task=pretrain's model.pt, or the file in git:
# git show 95c4123:vint_adapt/weights/vint_source40.pt > vint_source40.pt>.
# Resume an interrupted run with the same command and task.resume=auto.
defaults:
  - pretrain
  - _self_
task:
  name: pretrain_bright
  label: Pretraining, continued on bright looks (${task.goal} goals)
  init: pretrained
data:
  towns: [generated:0-39, bright:0-39]
optim:
  lr: 1e-4
  warmup_epochs: 0.02
trainer:
  max_steps: 3000
  val_check_interval: 500
