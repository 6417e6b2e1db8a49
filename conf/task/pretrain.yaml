# @package _global_
# Pretraining from scratch on generated source towns: the recipe of the shipped foundation backbone (the
# released ViNT weights cannot be downloaded here). 40 generated towns x 0.125 h = 5 h of driving, image goals
# with negatives, 9,000 AdamW steps of 16 windows (peak lr 1.5e-4, cosine, ~140 warmup steps), in runs of 8
# consecutive windows whose shared frames are encoded once (data.window_group), no colour jitter, dormant
# decoder units revived every 1,000 steps. The official peak lr 5e-4 goes with batches of 64-256: at batch 16
# it left the action head at the constant guess (results/README.md, session 12).
# Resume an interrupted run with the same command and task.resume=auto.
task:
  name: pretrain
  family: Pretraining
  label: Pretraining (${task.goal} goals)
  kind: train
  goal: image
  init: scratch
  freeze: []
  evaluate_after: false
data:
  towns: [generated:0-39]
  pool_hours: 0.125
  window_group: 8
  # none: jitter held the distance head at a constant guess (paired probe, results/README.md session 9); the
  # shipped backbone ran 0.3 for its first 10,000 steps and 0 after (its record in vint_adapt/weights/)
  colour_jitter: 0.0
optim:
  lr: 1.5e-4
  schedule: cosine
  warmup_epochs: 0.05
  # ReDo (vint_adapt/model/dormant.py): units at or below 0 x their layer's mean activation, every 1,000 steps
  revive_dormant: 0.0
  revive_dormant_every: 1000
trainer:
  max_epochs: 100
  max_steps: 9000
  val_check_interval: 1000  # steps, across epochs
  check_val_every_n_epoch: null
  limit_val_batches: 25
