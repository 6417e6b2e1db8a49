# @package _global_
# The GNM backbone of the paper's GNM rows (issue 20): GNM pretrained by the shipped backbone's first recipe
# (+experiment=s18_pretrain_gnm, task=pretrain_gnm: 9,000 steps on generated:0-39), its model.pt the starting
# point of every GNM adaptation row and of GNM's second pretraining stage.
backbone:
  arch: gnm
  obs_encoding_size: 1024
  checkpoint: outputs/s18/pretrain_gnm/model.pt
