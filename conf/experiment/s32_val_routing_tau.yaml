# @package _global_
# Session 32 (issue 18, the routing gap): the routing recipe (command_adapt + lateral shift 0.5, 4 target
# trajectories, 50 val episodes) on the shipped vint_source120 with the image recipe's quicker return
# (data.lateral_shift_recovery_s 0.3, chosen on val for image goals in session 29) and with the default 0.5 s, seeds
# 0-1 (the default's seed 0 is session 31's outputs/s31/val/tau3k_command_adapt_shift0.5_h0.06_s0, 0.901: the same
# data, steps, seed and episodes, so the sweep skips it there only if run into that folder; here it is seed 1).
#   python -m vint_adapt -m +experiment=s32_val_routing_tau
#   python -m vint_adapt -m +experiment=s32_val_routing_tau seed=1 data.lateral_shift_recovery_s=0.5,0.3
defaults:
  - /study/s8_adapt
  - override /task: command_adapt
backbone:
  checkpoint: vint_adapt/weights/vint_source120.pt  # the backbone it ran on (session 31's ship script exports it)
data:
  lateral_shift: 0.5
eval:
  episodes: 50
hydra:
  sweep:
    dir: outputs/s32/val
    subdir: ${task.name}_shift${data.lateral_shift}_tau${data.lateral_shift_recovery_s}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.lateral_shift_recovery_s: 0.3
      data.hours: 0.06
      seed: 0
