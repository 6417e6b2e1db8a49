# @package _global_
# ViNT's architecture trained on the target data like task=scratch, its EfficientNet encoders starting from a
# local file (e.g. the ImageNet or VC-1 weights a user has; nothing is downloaded):
#   python -m vint_adapt task=encoder_file_init backbone.encoder_init=file:<encoder state_dict> task.family=ImageNet
defaults:
  - scratch
  - _self_
task:
  name: encoder_file_init
  family: Encoder from file
  label: ${task.family} encoder (${task.goal} goals)
backbone:
  encoder_init: ???
