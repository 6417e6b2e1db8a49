# @package _global_
# Session 29 (issue 18, in-lane): the image-goal recipe with the lateral shift (s28_val_image_shift's p = 0.5) and a
# quicker return in its labels, data.lateral_shift_recovery_s 0.3 s against 0.5 s. Why: on val the shifted policy
# weaves ±1-2 m with a ~10 s period (it reads its offset at -0.41 m/m where the 0.5 s labels say -0.72), so it
# keeps its lane 0.52 of the time while finishing 0.87 of its routes. 4 target trajectories, 50 val episodes
# (outputs/s29/val/<task>_act1-4_shift0.5_tau<s>_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s29_val_image_recovery
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - override /task: image_finetune
data:
  lateral_shift: 0.5
eval:
  episodes: 50
hydra:
  sweep:
    dir: outputs/s29/val
    subdir: ${task.name}_act1-4_shift${data.lateral_shift}_tau${data.lateral_shift_recovery_s}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.lateral_shift_recovery_s: 0.3
      data.hours: 0.06
      seed: 0
