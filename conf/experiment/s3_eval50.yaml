# @package _global_
# Session 3: every model of session 2 re-evaluated on 50 test-town episodes (the table keeps, per model and town,
# the evaluation with the most episodes), into outputs/study3/eval50/<model folder name>.
defaults:
  - override /task: evaluate
  - override /env: test
eval:
  episodes: 50
logger:
  wandb: false
hydra:
  sweep:
    dir: outputs/study3/eval50
    subdir: ${basename:${checkpoint}}
  sweeper:
    params:
      checkpoint: outputs/study2/scratch_gps_0.02h_s0,outputs/study2/scratch_gps_0.02h_s1,outputs/study2/scratch_gps_0.02h_s2,outputs/study2/gps_frozen_0.02h_s0,outputs/study2/gps_frozen_0.06h_s0,outputs/study2/gps_frozen_0.02h_s1,outputs/study2/gps_frozen_0.02h_s2,outputs/study2/gps_adapt_0.02h_s0,outputs/study2/scratch_image_0.02h_s0,outputs/study2/frozen_encoder_0.02h_s0,outputs/study2/frozen_encoder_0.06h_s0,outputs/study2/command_frozen_0.02h_s0,outputs/study2/command_frozen_0.06h_s0
