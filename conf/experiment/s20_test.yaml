# @package _global_
# Session 20 (issue 18, item 6): the recipes chosen on val, adapted from the backbone shipped in session 20
# (vint_source80: the session-14 backbone + task=pretrain_bright; its val rows in results/README.md, session 19)
# with 4 target trajectories (data.hours=0.06 of the study's 0.35 h pool), seeds 0-2, each final model evaluated
# once in the held-out test town with 50 episodes (outputs/s20/test/<task>_h<hours>_s<seed>), on the episodes of
# session 16's GPS and session 17's routing rows (the shipped session-14 backbone).
#   python -m vint_adapt -m +experiment=s20_test                        (routing and GPS)
#   python -m vint_adapt -m +experiment=s20_test_image                  (image goals)
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: command_frozen_encoder
hydra:
  sweep:
    dir: outputs/s20/test
    subdir: ${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: command_frozen_encoder,gps_frozen_encoder
      data.hours: 0.06
      seed: 0,1,2
