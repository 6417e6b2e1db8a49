# @package _global_
# A topological map of the selected town (env=) from recorded traversals: `data.pool_hours` of autopilot driving
# there (collected once, cached), a node every graph.node_every frames, shortcut edges from the distance head of
# checkpoint= (a model with image goals) below graph.shortcut_threshold frames, or from the recorded poses with
# graph.distance=oracle; graph.source=lanes maps it from one drive along every lane's centre instead (no shortcuts,
# no model needed). Written into the run folder: graph.json and nodes/ (vint_adapt/navigation/topomap.py).
#   python -m vint_adapt task=topomap env=test checkpoint=<run dir or model.pt>
task:
  name: topomap
  kind: topomap
  goal: image
