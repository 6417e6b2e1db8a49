# @package _global_
# Session 4: s4_command_frozen_seeds' recipe (the command adapter on the frozen backbone, lr 1e-3, 0.02 h) on the
# colour-jittered backbone, seed 0 (outputs/study4/command_frozen_cj_s0).
defaults:
  - s4_command_frozen_seeds
backbone:
  checkpoint: outputs/study4/pretrain_cj/model.pt
hydra:
  sweep:
    subdir: command_frozen_cj_s${seed}
  sweeper:
    params:
      seed: "0"
