# @package _global_
# Explore towards a far goal (the end of a >= 300 m route) with no traversal of the route: candidate subgoal
# images (explore.proposer=bank: frames of topomap=, a task=topomap folder of the town, less those recorded
# within explore.exclude_route_m of the route) are grounded by checkpoint='s distance and waypoints, the one whose
# estimated position best serves the goal's position is driven to; the car's frames grow a graph, saved as
# explored_map/ (vint_adapt/navigation/explore.py). A turn off the route is a detour, not a failure
# (eval.reroute): the route is planned again from the lane taken.
#   python -m vint_adapt task=explore env=test topomap=<task=topomap folder> checkpoint=<model> eval.episodes=10
task:
  name: explore
  family: Navigation
  label: ViNT exploring towards a goal position
  kind: evaluate
  goal: image
policy: explore
eval:
  route_length: 300.0
  max_steps: 600  # 150 s at 4 Hz: twice a 300 m route at the autopilot's pace
  reroute: true
