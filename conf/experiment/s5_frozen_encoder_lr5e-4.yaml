# @package _global_
# Session 5: s4_frozen_encoder_seeds' recipe (ViNT-FE on the plain backbone, 0.02 h) at lr 5e-4, seeds 0-2
# (outputs/study5/frozen_encoder_lr5e-4_s<seed>).
defaults:
  - s4_frozen_encoder_seeds
optim:
  lr: 5e-4
hydra:
  sweep:
    dir: outputs/study5
    subdir: frozen_encoder_lr5e-4_s${seed}
  sweeper:
    params:
      seed: 0,1,2
