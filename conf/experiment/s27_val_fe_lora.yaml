# @package _global_
# Session 27 (issue 18, item 6): the paper's ViNT-FE (encoders frozen, Transformer and heads trained) and LoRA
# (peft adapters on the Transformer and heads) image-goal rows on the shipped backbone, their learning rate chosen
# here on val (4 target trajectories, seed 0, 20 episodes) with the image rows' goal settings, before each meets
# the test town. The recipes' own rates are 1e-4 (frozen_encoder) and 5e-4 (lora_finetune): each is tried with both.
#   python -m vint_adapt -m +experiment=s27_val_fe_lora
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - override /task: frozen_encoder
hydra:
  sweep:
    dir: outputs/s27/val
    subdir: ${task.name}_act1-4_lr${optim.lr}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: frozen_encoder,lora_finetune
      optim.lr: 1e-4,5e-4
      data.hours: 0.06
      seed: 0
