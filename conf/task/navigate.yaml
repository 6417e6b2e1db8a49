# @package _global_
# Drive to a far image goal (the end of a >= 300 m route) over a topological map of the town: localise with the
# distance head of checkpoint= (graph.localize=pixels: the node by the frame's pixels; graph.localize=oracle: with
# the pose, a reference), plan the shortest path, give ViNT the next subgoal image, re-plan every step
# (vint_adapt/navigation/navigate.py). graph.mode=direct gives the far goal image straight to ViNT with no map
# (the baseline).
#   python -m vint_adapt task=navigate env=test topomap=<task=topomap folder> checkpoint=<model> eval.episodes=10
task:
  name: navigate
  family: Navigation
  label: ViNT over a topological map
  kind: evaluate
  goal: image
policy: navigate
eval:
  route_length: 300.0
  max_steps: 600  # 150 s at 4 Hz: twice a 300 m route at the autopilot's pace
