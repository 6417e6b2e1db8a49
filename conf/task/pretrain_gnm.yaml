# @package _global_
# GNM (vint_adapt/model/gnm.py) pretrained by the same recipe on the same source data and budget as ViNT's
# shipped backbone (task=pretrain): the paper's lower-capacity navigation prior. Adapt it with any recipe and
# backbone.arch=gnm backbone.obs_encoding_size=1024 backbone.checkpoint=<its model.pt>.
defaults:
  - pretrain
  - _self_
task:
  name: pretrain_gnm
  family: Pretraining (GNM)
  label: GNM pretraining (${task.goal} goals)
backbone:
  arch: gnm
  obs_encoding_size: 1024
