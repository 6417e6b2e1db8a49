# @package _global_
# The goal settings of the image-goal test rows (chosen on val in session 17): actions trained for goals 1-4 frames
# ahead, distance classes up to 8, the goal given 0.75 s ahead in the closed loop.
data:
  max_dist_cat: 8
  max_action_distance: 5
eval:
  goal_horizon_s: 0.75
