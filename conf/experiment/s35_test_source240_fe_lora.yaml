# @package _global_
# Session 35 (issue 18, item 6): session 27's ViNT-FE and LoRA image rows (+experiment=s27_test_fe_lora: lr 1e-4
# chosen on val by s27_val_fe_lora, the image rows' goal settings, 4 target trajectories, 800 steps) on the shipped
# vint_source240 instead of vint_source80, seeds 0-2, each final model once in the held-out test town with 50
# episodes on the episodes of the other image rows. Seed-major.
#   python -m vint_adapt -m +experiment=s35_test_source240_fe_lora
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: frozen_encoder
backbone:
  checkpoint: vint_adapt/weights/vint_source240.pt
optim:
  lr: 1e-4
hydra:
  sweep:
    dir: outputs/s35/test
    subdir: source240_${task.name}_act1-4_lr${optim.lr}_h${data.hours}_s${seed}
  sweeper:
    params:
      seed: 0,1,2
      task: frozen_encoder,lora_finetune
      data.hours: 0.06
