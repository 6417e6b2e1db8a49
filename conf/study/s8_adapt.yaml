# @package _global_
# The study on the shipped backbone (issue 18, item 6), val protocol: target data from one 0.35 h pool (its
# train split holds >= 16 whole 60 s trajectories; data.hours 0.01 / 0.02 / 0.06 / 0.26 select 1 / 2 / 4 / 16
# of them, nested), 800 AdamW steps of batch 16, validation every 10 epochs, then 20 closed-loop episodes in the
# val town, where every setting is chosen. Final models meet the test town once (an s8_test experiment).
data:
  pool_hours: 0.35
  hours: 0.06
trainer:
  max_epochs: 1000
  max_steps: 800
  check_val_every_n_epoch: 10
  enable_progress_bar: false
eval:
  env: val
  episodes: 20
logger:
  wandb: false
