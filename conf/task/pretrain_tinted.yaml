# @package _global_
# Continued pretraining for look robustness (issue 18), second stage: task=pretrain_bright's backbone trained
# on, with the same objective, on all three generated families: `generated:0-39`, `bright:0-39` and
# `tinted:0-39` (colour casts of every hue on grounds and roads, saturated yellow edge lines in half its towns;
# vint_adapt/sim/town_generator.py), 0.125 h each, 15 h in all. 3,000 AdamW steps of 16 windows, peak lr 1e-4,
# cosine, short warmup. The held-out rule holds for every family. Point backbone.checkpoint at the first
# stage's model.pt (experiments s19_pretrain_bright, then s19_pretrain_tinted).
# Resume an interrupted run with the same command and task.resume=auto.
defaults:
  - pretrain_bright
  - _self_
task:
  name: pretrain_tinted
  label: Pretraining, continued on bright and tinted looks (${task.goal} goals)
data:
  towns: [generated:0-39, bright:0-39, tinted:0-39]
