# @package _global_
# Session 4: s4_frozen_encoder_seeds' recipe (ViNT-FE, 0.02 h) on the colour-jittered backbone, seed 0
# (outputs/study4/frozen_encoder_cj_s0).
defaults:
  - s4_frozen_encoder_seeds
backbone:
  checkpoint: outputs/study4/pretrain_cj/model.pt
hydra:
  sweep:
    subdir: frozen_encoder_cj_s${seed}
  sweeper:
    params:
      seed: "0"
