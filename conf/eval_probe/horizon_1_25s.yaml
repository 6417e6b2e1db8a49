# @package _global_
# Evaluation probe: goal 1.25 s ahead (default 1.5).
eval:
  goal_horizon_s: 1.25
