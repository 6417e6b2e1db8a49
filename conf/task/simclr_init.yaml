# @package _global_
# The paper's SimCLR row: ViNT's architecture trained on the target data like task=scratch, its EfficientNet
# encoders starting from task=simclr's (made on demand and cached when missing). The goal follows task.goal.
defaults:
  - scratch
  - _self_
task:
  name: simclr_init
  family: SimCLR
  label: SimCLR encoder (${task.goal} goals)
backbone:
  encoder_init: simclr
