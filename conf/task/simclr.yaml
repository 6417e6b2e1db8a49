# @package _global_
# SimCLR on the source towns' frames (the same 40 generated towns x 0.125 h as task=pretrain): an EfficientNet
# for the paper's self-supervised comparison row (backbone.encoder_init=simclr, task=simclr_init). Two random
# views of each of 64 frames a step (crop, flip, colour), NT-Xent at temperature 0.2, 5,000 AdamW steps.
# Writes encoder.pt into the run folder; resume an interrupted run with task.resume=auto.
task:
  name: simclr
  family: SimCLR
  label: SimCLR encoder
  kind: simclr
  goal: image
  init: scratch
  evaluate_after: false
data:
  towns: [generated:0-39]
  pool_hours: 0.125
  batch_size: 64
optim:
  lr: 1e-3
  schedule: cosine
  warmup_epochs: 0.1
trainer:
  max_epochs: 100
  max_steps: 5000
  val_check_interval: 500  # steps, across epochs
  check_val_every_n_epoch: null
  limit_val_batches: 20
