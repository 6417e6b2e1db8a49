# @package _global_
# Sessions 2 and 4 pretraining: the pretrain recipe with these overrides (6 epochs of a 0.2 h pool per town).
# Then the recipe read the three hand-made source towns (~2,050 steps); today it reads conf/task/pretrain.yaml's
# towns, so a re-run pretrains another backbone. Used by s2_pretrain and s4_pretrain_cj. The optimiser settings
# are pinned to those of the sessions (the recipe changed them in session 14).
defaults:
  - override /task: pretrain
data:
  pool_hours: 0.2
optim:
  lr: 5e-4
  warmup_epochs: 0.35
  revive_dormant: null
  revive_dormant_every: 0
trainer:
  max_epochs: 6
  max_steps: 20000
  enable_progress_bar: false
logger:
  wandb: false
