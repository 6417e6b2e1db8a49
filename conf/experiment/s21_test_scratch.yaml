# @package _global_
# Session 21 (issue 18, targets): scratch with routing commands, the comparison for session 20's routing test
# rows (+experiment=s20_test). Same target data (4 trajectories, data.hours=0.06 of the study's pool), steps and
# seeds (0-2), each final model evaluated once in the held-out test town with 50 episodes, on those rows'
# episodes (outputs/s21/test/scratch_routing_h0.06_s<seed>). No mirroring: on val it made routing leave the road
# at junctions (session 17: success 0.694 -> 0.480); the scratch recipe's lr is its own, chosen on val.
#   python -m vint_adapt -m +experiment=s21_test_scratch              (routing)
#   python -m vint_adapt -m +experiment=s21_test_scratch_image        (image goals)
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: scratch
task:
  goal: routing
hydra:
  sweep:
    dir: outputs/s21/test
    subdir: ${task.name}_${task.goal}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.hours: 0.06
      seed: 0,1,2
