# @package _global_
# Session 28 (issue 18, item 6; issue 19's image policy): data.lateral_shift (training items moved sideways, labels
# returning to the path; vint_adapt/data/lateral_shift.py) for the image-goal recipe on the shipped backbone, with
# the image rows' goal settings, 4 target trajectories, seeds 0-1, 50 episodes in the val town (20 cannot tell
# two seeds' 0.1 apart), against the same recipe without it (outputs/s28/val/<task>_act1-4_shift<p>_h0.06_s<seed>).
#   python -m vint_adapt -m +experiment=s28_val_image_shift
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - override /task: image_finetune
eval:
  episodes: 50
hydra:
  sweep:
    dir: outputs/s28/val
    subdir: ${task.name}_act1-4_shift${data.lateral_shift}_h${data.hours}_s${seed}
  sweeper:
    params:
      data.lateral_shift: 0.0,0.5
      data.hours: 0.06
      seed: 0,1
