# @package _global_
# Session 27 (issue 18, item 6): the ViNT-FE and LoRA image rows on the shipped backbone in the held-out test
# town, at the learning rate chosen on val by s27_val_fe_lora (1e-4 for both: val success FE 0.546 against 0.208
# at 5e-4, LoRA 0.417 against 0.376), with the image rows' goal settings, 4 target trajectories, 800 steps,
# seeds 0-2, 50 episodes on the episodes of the other image rows (image_finetune, scratch, GNM, SimCLR).
#   python -m vint_adapt -m +experiment=s27_test_fe_lora
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: frozen_encoder
optim:
  lr: 1e-4
hydra:
  sweep:
    dir: outputs/s27/test
    subdir: ${task.name}_act1-4_lr${optim.lr}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: frozen_encoder,lora_finetune
      data.hours: 0.06
      seed: 0,1,2
