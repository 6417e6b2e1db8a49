#!/usr/bin/env bash
# Session 27 (issue 19, item 6): exploring towards a far goal (>= 300 m routes) in the val town with no traversal of
# the route, against the far goal image given straight to ViNT, on the same 10 episodes, both with eval.reroute
# (a turn off the route is a detour). The model: the shipped backbone zero-shot (image goals; MODEL= for another).
# The subgoal bank: the frames of a val map (task=topomap, oracle edges: only its frames are used), less those
# within 10 m of each route (explore.exclude_route_m); "bank_all" keeps them (a prior drive of the roads, no graph).
# Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
M=${MODEL:-vint_adapt/weights/vint_source80.pt}
N=${NAME:-vint_source80}
MAP=outputs/s27/maps/val_oracle
[[ -f $MAP/graph.json ]] || "$PY" -m vint_adapt task=topomap env=val graph.distance=oracle logger.wandb=false \
  hydra.run.dir=$MAP
for variant in "explore task=explore" "explore_bank_all task=explore explore.exclude_route_m=0" \
               "direct task=navigate graph.mode=direct eval.reroute=true"; do
  set -- $variant; name=$1; shift
  [[ -f outputs/s27/explore_val/${N}_$name/summary.json ]] && continue
  "$PY" -m vint_adapt "$@" env=val topomap=$MAP checkpoint=$M eval.episodes=10 logger.wandb=false \
    hydra.run.dir=outputs/s27/explore_val/${N}_$name
done
