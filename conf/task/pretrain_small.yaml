# @package _global_
# A small pretraining (4 generated source towns x 0.1 h, 600 steps, ~6 min on 2 CPU cores): what an on-demand
# pretraining runs with task.pretrain_recipe=pretrain_small, e.g. for an architecture the shipped backbone does
# not have. It steers a little; the shipped backbone (conf/task/pretrain.yaml's recipe) is the one to adapt.
defaults:
  - pretrain
  - _self_
task:
  name: pretrain_small
data:
  towns: [generated:0-3]
  # 0.1 h a town: a pool of two or three trajectories would give half of them to validation
  pool_hours: 0.1
# its own optimiser settings, as measured before session 14: a 600-step cosine decays early enough for 5e-4
optim:
  lr: 5e-4
  warmup_epochs: 0.35
  revive_dormant: null
  revive_dormant_every: 0
trainer:
  max_steps: 600
  val_check_interval: 200
