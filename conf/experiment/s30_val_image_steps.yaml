# @package _global_
# Session 30 (issue 18, in-lane): the image-goal recipe of the session-29 test rows (lateral shift 0.5, return
# 0.3 s) trained twice as long, 1,600 steps against 800. Why: on recorded val drives (open loop, centred states)
# its waypoints smooth the curvature profile, turning in early at a curve's entry and straightening early at its
# exit (0.2-0.4 m at the fifth waypoint), and closed loop it sits 0.3 m inside every curve from its first metres;
# with the shift each epoch draws new moves, so more steps see more of them. 4 target trajectories, 50 val
# episodes (outputs/s30/val/<task>_act1-4_shift0.5_tau0.3_steps<n>_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s30_val_image_steps
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - override /task: image_finetune
data:
  lateral_shift: 0.5
  lateral_shift_recovery_s: 0.3
eval:
  episodes: 50
hydra:
  sweep:
    dir: outputs/s30/val
    subdir: ${task.name}_act1-4_shift${data.lateral_shift}_tau${data.lateral_shift_recovery_s}_steps${trainer.max_steps}_h${data.hours}_s${seed}
  sweeper:
    params:
      trainer.max_steps: 1600
      data.hours: 0.06
      seed: 0,1
