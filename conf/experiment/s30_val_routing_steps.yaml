# @package _global_
# Session 30 (issue 18, routing): the routing recipe of the session-28 test rows (command_adapt, lateral shift
# 0.5) trained twice as long, 1,600 steps against 800 (its cosine schedule stretched to the new length), as
# +experiment=s30_val_image_steps asks of the image recipe. Against s28_val_routing_shift's 0.900 / 0.622 (seed 0).
# 4 target trajectories, 50 val episodes (outputs/s30/val/<task>_shift0.5_steps<n>_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s30_val_routing_steps
defaults:
  - /study/s8_adapt
  - override /task: command_adapt
data:
  lateral_shift: 0.5
eval:
  episodes: 50
hydra:
  sweep:
    dir: outputs/s30/val
    subdir: ${task.name}_shift${data.lateral_shift}_steps${trainer.max_steps}_h${data.hours}_s${seed}
  sweeper:
    params:
      trainer.max_steps: 1600
      data.hours: 0.06
      seed: 0
