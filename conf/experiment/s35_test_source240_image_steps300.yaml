# @package _global_
# Session 35 (issue 18, in-lane): session 33's image rows on vint_source240 (+experiment=s33_test_source240_image:
# image_finetune, lateral shift 0.5 with the 0.3 s return, 4 target trajectories) fine-tuned for 300 steps instead
# of 800 (the warmup and cosine decay scaled to the run; with validation every 10 epochs none falls inside, so the
# model is the last). Why: on test the image rows' in-lane falls as fine-tuning goes on (1 / 2 / 4 / 16
# trajectories, best checkpoints at steps 110-360 / 220 / 430-780 / 800: 0.60 / 0.57 / 0.52 / 0.44), and on val
# (results/session35/val_steps.sh) 300 steps kept the lane better: seeds 0-1 0.955 / 0.652 against 0.963 / 0.600
# at 800 (seed 0 0.931 / 0.658 against 0.953 / 0.545, its steady straight offset -0.65 -> -0.13 m; seed 1 0.978 /
# 0.645 against 0.972 / 0.654). Each final model once in the held-out test town, 50 episodes, on the episodes of the
# other image rows. Result (session 35): 0.917 / 0.491 against 800 steps' 0.939 / 0.516: not adopted.
#   python -m vint_adapt -m +experiment=s35_test_source240_image_steps300
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: image_finetune
task:
  goal: image
backbone:
  checkpoint: vint_adapt/weights/vint_source240.pt
data:
  lateral_shift: 0.5
  lateral_shift_recovery_s: 0.3
trainer:
  max_steps: 300
hydra:
  sweep:
    dir: outputs/s35/test
    subdir: source240_${task.name}_${task.goal}_act1-4_shift${data.lateral_shift}_tau${data.lateral_shift_recovery_s}_steps${trainer.max_steps}_h${data.hours}_s${seed}
  sweeper:
    params:
      seed: 0,1,2
      data.hours: 0.06
