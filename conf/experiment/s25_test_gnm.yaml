# @package _global_
# Session 25 (issue 20): the paper's GNM row for routing commands in the held-out test town. ViNT's routing
# recipe chosen on val (command_frozen_encoder) on the GNM backbone pretrained by the shipped backbone's first
# recipe (task=pretrain_gnm, +experiment=s18_pretrain_gnm; the backbone of session 19's GNM GPS rows), 4 target
# trajectories, 800 steps, 50 test episodes, on the episodes of session 20's ViNT and session 21's scratch rows.
# Session 19's val row (seed 0): 0.728 / 0.509 against ViNT's 0.694 / 0.576. Seeds 0-2 (run in session 26, and
# with the image rows' seeds 0-2 again in session 27).
#   python -m vint_adapt -m +experiment=s25_test_gnm              (routing)
#   python -m vint_adapt -m +experiment=s25_test_gnm_image        (image goals)
defaults:
  - /study/s8_adapt
  - /study/gnm_backbone
  - /study/test_town
  - override /task: command_frozen_encoder
task:
  family: GNM
hydra:
  sweep:
    dir: outputs/s25/test_gnm
    subdir: gnm_${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
