# @package _global_
# Session 12 (issue 18): the GPS recipe chosen on val (task=gps_frozen_encoder, session 11) and scratch with GPS
# goals, trained on 1 and 4 target trajectories (data.hours 0.01 / 0.06 of the study's 0.35 h pool), seeds 0-2,
# each evaluated once in the held-out test town with 50 episodes
# (outputs/s12/test/<task>_h<hours>_s<seed>).
#   python -m vint_adapt -m +experiment=s12_test_gps
defaults:
  - /study/s8_adapt
  - /study/test_town
task:
  goal: position
  # the position goals of the time (session 15 moved the default to 0.75-1.25 s, given 1.0 s ahead)
  goal_options: {min_horizon_s: 1.25, max_horizon_s: 1.75, lead_s: 1.5}
hydra:
  sweep:
    dir: outputs/s12/test
    subdir: ${task.name}_h${data.hours}_s${seed}
  sweeper:
    params:
      task: gps_frozen_encoder,scratch
      data.hours: 0.01,0.06
      seed: 0,1,2
