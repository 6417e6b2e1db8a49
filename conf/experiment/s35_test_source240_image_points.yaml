# @package _global_
# Session 35 (issue 18, item 6): the study's 1-, 2- and 16-target-trajectory points of the image rows on the
# shipped vint_source240 (data.hours 0.01 / 0.02 / 0.26 of the study's 0.35 h pool), with the 4-trajectory recipe
# chosen on val (image_finetune, lateral shift 0.5 with the 0.3 s return, the image rows' goal settings; session 33's
# +experiment=s33_test_source240_image), not re-chosen per size. Each final model once in the held-out test town,
# 50 episodes, on the episodes of every other row. Seed-major, so every size gets seed 0 first.
#   python -m vint_adapt -m +experiment=s35_test_source240_image_points
defaults:
  - /study/s8_adapt
  - /study/image_goal_rows
  - /study/test_town
  - override /task: image_finetune
task:
  goal: image
backbone:
  checkpoint: vint_adapt/weights/vint_source240.pt
data:
  lateral_shift: 0.5
  lateral_shift_recovery_s: 0.3
hydra:
  sweep:
    dir: outputs/s35/test
    subdir: source240_${task.name}_${task.goal}_act1-4_shift${data.lateral_shift}_tau${data.lateral_shift_recovery_s}_h${data.hours}_s${seed}
  sweeper:
    params:
      seed: 0,1,2
      data.hours: 0.01,0.02,0.26
