# @package _global_
# Session 29 (issue 18, in-lane): the image-goal recipe with the lateral shift (p = 0.5, session 28) and the
# heading shift (data.heading_shift, training items turned up to 5 degrees, labels returning to the path). Why:
# the shifted policy weaves ±1-2 m with a ~10 s period on val; the offset probe reads its heading slope at -3.5
# against the autopilot's -10 (too little damping for the offset it now reads). 4 target trajectories, 50 val
# episodes, seeds 0-1 (outputs/s29/val/<task>_act1-4_shift0.5_turn<p>_h0.06_s<seed>); the shift-only pair is
# session 28's (outputs/s28/val/image_finetune_act1-4_shift0.5_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s29_val_image_heading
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
    subdir: ${task.name}_act1-4_shift${data.lateral_shift}_turn${data.heading_shift}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.heading_shift: 0.5
      data.hours: 0.06
      seed: 0,1
