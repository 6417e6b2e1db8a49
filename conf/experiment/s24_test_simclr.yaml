# @package _global_
# Session 24 (issue 20): the paper's SimCLR row in the held-out test town, next to the shipped backbone's and
# scratch's 4-trajectory rows (sessions 16, 20, 21): ViNT's architecture trained on the same target data
# (4 trajectories, data.hours=0.06), steps and evaluation episodes as scratch (task=simclr_init is task=scratch
# with the EfficientNet encoders starting from a SimCLR encoder; scratch's recipe, lr and schedule were chosen
# on val for this architecture trained whole, so the row uses them unchanged). The encoder is session 24's
# task=simclr run (600 steps on the source towns' frames, outputs/s24/simclr; results/session24/simclr_rows.sh).
# Routing commands and GPS positions here, image goals in s24_test_simclr_image; seeds 0-2 (session 27).
#   python -m vint_adapt -m +experiment=s24_test_simclr
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: simclr_init
backbone:
  encoder_init: file:outputs/s24/simclr/encoder.pt
hydra:
  sweep:
    dir: outputs/s24/test
    subdir: ${task.name}_${task.goal}_h${data.hours}_s${seed}
  sweeper:
    params:
      task.goal: routing,position
      data.hours: 0.06
      seed: 0,1,2
