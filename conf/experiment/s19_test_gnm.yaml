# @package _global_
# Session 19 (issue 20): the paper's GNM row for position goals. The GPS recipe chosen on val for ViNT
# (task=gps_frozen_encoder, session 16) on the GNM backbone pretrained by the shipped backbone's recipe
# (task=pretrain_gnm, 9,000 steps, outputs/s18/pretrain_gnm/model.pt; val seed 0, 4 trajectories: 0.942 /
# 0.965 against ViNT's 0.975 / 0.972). 1 and 4 target trajectories, seeds 0-2, each evaluated once in the
# held-out test town with 50 episodes, next to session 16's ViNT rows on the same episodes.
#   python -m vint_adapt -m +experiment=s19_test_gnm
defaults:
  - /study/s8_adapt
  - /study/gnm_backbone
  - /study/test_town
  - override /task: gps_frozen_encoder
task:
  family: GNM
hydra:
  sweep:
    dir: outputs/s19/test_gnm
    subdir: gnm_${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06,0.01
      seed: 0,1,2
