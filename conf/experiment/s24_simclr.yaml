# @package _global_
# Session 24 (issue 20): the SimCLR encoder of the paper's self-supervised comparison row: task=simclr on the
# source towns' frames (the shipped backbone's first 40 towns), 600 steps of 64 frames in two views (77k views,
# about one pass over the 72k training frames; the recipe's 5,000 steps would take ~7 h on one core here, ~5 s a
# step). Its encoder.pt starts the s24_test_simclr rows. ~50 min on one core of the 2-core CPU beside another
# job; resume with task.resume=auto.
#   python -m vint_adapt -m +experiment=s24_simclr
defaults:
  - override /task: simclr
trainer:
  max_steps: 600
  val_check_interval: 300
  enable_progress_bar: false
logger:
  wandb: false
hydra:
  sweep:
    dir: outputs/s24
    subdir: simclr
