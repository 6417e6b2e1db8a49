# @package _global_
# Issue 20: GNM's second pretraining stage, so that GNM gets the shipped ViNT backbone's whole budget and data:
# vint_source80 is task=pretrain (9,000 steps on generated:0-39) then task=pretrain_bright (3,000 steps on
# generated:0-39 + bright:0-39). This is the second stage for GNM, from s18_pretrain_gnm's model.pt (the
# first). Its model.pt is the backbone.checkpoint of the GNM rows. ~30-50 min on both cores of the 2-core CPU;
# resume with task.resume=auto.
#   python -m vint_adapt -m +experiment=s23_pretrain_gnm_bright
defaults:
  - /study/gnm_backbone
  - override /task: pretrain_bright
task:
  family: Pretraining (GNM)
  label: GNM pretraining, continued on bright looks (${task.goal} goals)
logger:
  wandb: false
trainer:
  enable_progress_bar: false
hydra:
  sweep:
    dir: outputs/s23
    subdir: pretrain_gnm_bright
