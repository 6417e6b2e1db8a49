# @package _global_
# Sessions 2-5 adaptation settings: target-town data from a 0.1 h pool (data.hours selects whole 60 s
# trajectories of it), 800 AdamW steps of batch 16, validation every 10 epochs, then 10 closed-loop episodes
# (eval.env: the test town then, today's default now). /study/s3_train: the same with 50 episodes.
defaults:
  - override /env: target
data:
  pool_hours: 0.1
trainer:
  max_epochs: 1000
  max_steps: 800
  check_val_every_n_epoch: 10
  enable_progress_bar: false
eval:
  episodes: 10
logger:
  wandb: false
# the position goals of the time (session 15 moved the default to 0.75-1.25 s, given 1.0 s ahead)
task:
  goal_options: {min_horizon_s: 1.25, max_horizon_s: 1.75, lead_s: 1.5}
