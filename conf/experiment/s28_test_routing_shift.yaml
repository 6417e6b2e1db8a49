# @package _global_
# Session 28 (issue 18, routing target): routing commands with data.lateral_shift=0.5, the whole-model recipe
# (command_adapt) chosen on val (+experiment=s28_val_routing_shift: 0.780 -> 0.900 at seed 0; the frozen-encoder
# recipe, 0.820 there in session 19, cannot take the shift), against scratch with the same shift, target data (4
# trajectories), steps and seeds; each final model once in the held-out test town with 50 episodes, on the
# episodes of the earlier routing rows (outputs/s28/test/<task>_routing_shift0.5_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s28_test_routing_shift
defaults:
  - /study/s8_adapt
  - /study/test_town
  - override /task: command_adapt
task:
  goal: routing
data:
  lateral_shift: 0.5
hydra:
  sweep:
    dir: outputs/s28/test
    subdir: ${task.name}_${task.goal}_shift${data.lateral_shift}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: command_adapt,scratch
      data.hours: 0.06
      seed: 0,1,2
