# @package _global_
# Sessions 2 and 4 pretraining: the pretrain recipe with these overrides (6 epochs of a 0.2 h pool per town).
# Then the recipe read the three hand-made source towns (~2,050 steps); today it reads conf/task/pretrain.yaml's
# towns, so a re-run pretrains another backbone. Used by s2_pretrain and s4_pretrain_cj.
defaults:
  - override /task: pretrain
data:
  pool_hours: 0.2
trainer:
  max_epochs: 6
  enable_progress_bar: false
logger:
  wandb: false
