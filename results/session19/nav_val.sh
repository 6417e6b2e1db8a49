#!/usr/bin/env bash
# Session 19 (issue 19): navigation over a map of the val town with the session-17 image recipe's seed-0 model
# (task=image_finetune on 4 target trajectories; outputs/s17/test/image_finetune_act1-4_h0.06_s0), 10 episodes of
# >= 300 m in each mode: the map (distance-head localisation), the map with pose localisation (a reference),
# the official single-path chain, and the far goal image with no map. Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
M=${MODEL:-outputs/s17/test/image_finetune_act1-4_h0.06_s0/model.pt}
N=${NAME:-s17img}
"$PY" -m vint_adapt task=topomap env=val checkpoint=$M logger.wandb=false hydra.run.dir=outputs/s19/maps/val_$N
for mode in "graph graph.mode=graph" "oracle graph.localize=oracle" "route graph.mode=route" "direct graph.mode=direct"; do
  set -- $mode; name=$1; shift
  "$PY" -m vint_adapt task=navigate env=val topomap=outputs/s19/maps/val_$N checkpoint=$M eval.episodes=10 \
    logger.wandb=false "$@" hydra.run.dir=outputs/s19/nav_val/${N}_$name
done
