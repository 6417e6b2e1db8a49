# @package _global_
# Session 16 (issues 16, 18): the GPS recipe chosen on val (task=gps_frozen_encoder on the shipped backbone)
# with this session's position goals, the position task's defaults since session 16 (chosen on val): drawn
# 0.5-1.0 s ahead in training and given 0.75 s ahead in evaluation. 1 and 4 target trajectories (data.hours
# 0.01 / 0.06 of the study's 0.35 h pool), seeds 0-2, each evaluated once in the held-out test town with 50
# episodes (outputs/s16/test_gps/<task>_h<hours>_s<seed>). Scratch with the same goals and its own setting
# chosen on val, left-right mirroring (val in-lane 0.471 -> 0.576, success 0.409 -> 0.857; the GPS recipe
# without it: 0.972, with it 0.955): add task=scratch data.mirror=0.5 (the session ran its 4-trajectory seeds as
# single runs, hydra.run.dir=outputs/s16/test_gps/scratch_mirror_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s16_test_gps
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: gps_frozen_encoder
task:
  goal: position  # for task=scratch too, whose recipe defaults to image goals
hydra:
  sweep:
    dir: outputs/s16/test_gps
    subdir: ${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.01,0.06
      seed: 0,1,2
