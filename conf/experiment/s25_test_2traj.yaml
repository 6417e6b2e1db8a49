# @package _global_
# Session 25 (issue 18, item 6): the 2-target-trajectory points, seeds 0-2 (data.hours=0.02 of the study's pool) of
# the shipped backbone's frozen-encoder recipes chosen on val at 4 trajectories (routing command_frozen_encoder,
# session 17; GPS gps_frozen_encoder, session 16), 800 steps, each final model once in the held-out test town with
# 50 episodes, on the episodes of the 1-, 4- and 16-trajectory rows.
#   python -m vint_adapt -m +experiment=s25_test_2traj
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: command_frozen_encoder
hydra:
  sweep:
    dir: outputs/s25/test
    subdir: ${task.name}_${task.goal}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: command_frozen_encoder,gps_frozen_encoder
      data.hours: 0.02
      seed: 0,1,2
