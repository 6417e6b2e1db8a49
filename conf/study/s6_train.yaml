# @package _global_
# Session 6 (issue 16) training settings: 4 target trajectories (0.06 h of a 0.1 h pool), 800 AdamW steps of
# batch 16, validation every 10 epochs, no evaluation after training (the val / test evaluations are their own
# experiments). Used by the s6_* experiments.
defaults:
  - override /task: scratch
data:
  hours: 0.06
  pool_hours: 0.1
trainer:
  max_epochs: 1000
  max_steps: 800
  check_val_every_n_epoch: 10
  enable_progress_bar: false
logger:
  wandb: false
task:
  evaluate_after: false
  # the position goals of the time (session 15 moved the default to 0.75-1.25 s, given 1.0 s ahead)
  goal_options: {min_horizon_s: 1.25, max_horizon_s: 1.75, lead_s: 1.5}
