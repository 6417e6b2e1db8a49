# @package _global_
# Session 2, short budget: the recipes' 8 epochs of whole-model fine-tuning (no step cap), GPS goals and image
# goals, 0.02 h, 10 episodes (outputs/study2_short/<recipe>).
defaults:
  - override /env: target
data:
  pool_hours: 0.1
  hours: 0.02
trainer:
  max_epochs: 8
  enable_progress_bar: false
eval:
  episodes: 10
logger:
  wandb: false
backbone:
  checkpoint: outputs/study2/pretrain/model.pt
hydra:
  sweep:
    dir: outputs/study2_short
    subdir: ${task.name}
  sweeper:
    params:
      task: gps_adapt,image_finetune
