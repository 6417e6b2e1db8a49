# @package _global_
# Session 35 (issue 18, targets: pretrained beats scratch by >= 0.15 at 1 trajectory in every goal modality):
# scratch with position goals at 1 target trajectory (data.hours=0.01 of the study's pool), the same data, steps
# and seeds (0-2) as the GPS rows at 1 trajectory (+experiment=s35_test_source240_gps_points), each final model
# once in the held-out test town with 50 episodes on the episodes of every other row. Scratch at 4 trajectories is
# session 21's (+experiment=s21_test_scratch).
#   python -m vint_adapt -m +experiment=s35_test_scratch_gps_1traj
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: scratch
task:
  goal: position  # task=scratch defaults to image goals
hydra:
  sweep:
    dir: outputs/s35/test
    subdir: ${task.name}_${task.goal}_h${data.hours}_s${seed}
  sweeper:
    params:
      seed: 0,1,2
      data.hours: 0.01
