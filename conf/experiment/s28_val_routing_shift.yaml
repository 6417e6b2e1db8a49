# @package _global_
# Session 28 (issue 18, routing): data.lateral_shift for the whole-model routing recipe (command_adapt; the
# frozen-encoder recipe reads cached features a shifted frame is not in) on the shipped backbone, 4 target
# trajectories, seed 0, 50 episodes in the val town, without and with it. A shifted item's goal position moves
# with the car, so the paper's lateral command rule labels it as closed-loop evaluation would
# (outputs/s28/val/<task>_shift<p>_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s28_val_routing_shift
defaults:
  - /study/s8_adapt
  - override /task: command_adapt
eval:
  episodes: 50
hydra:
  sweep:
    dir: outputs/s28/val
    subdir: ${task.name}_shift${data.lateral_shift}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.lateral_shift: 0.0,0.5
      data.hours: 0.06
      seed: 0
