#!/usr/bin/env bash
# Session 28 (issue 19): the image policy trained with data.lateral_shift over the val town's >= 300 m routes, 10
# episodes, every variant with eval.reroute=true, as session 27's nav_val.sh / explore_val.sh ran them: a map whose
# shortcuts the model's distance head links (task=topomap checkpoint=), navigated with the frame's pixels picking
# the node and with the pose (a reference); the official single-path chain along the episode's own route (pose
# localised); exploration with no map of the route; the far goal image straight to ViNT. HEAD=1 adds the map with
# the distance head localising (~0.4 s a step on the 2-core CPU). Then, as a diagnostic, a map with a node every 3
# frames (0.75 s, the goal spacing the image policy is trained on and the chain's) and edges from the poses
# (graph.distance=oracle: a privileged map), navigated with pixels and with the pose. MODEL= the image model (default: the val run of
# +experiment=s28_val_image_shift, shift 0.5, seed 0). Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
M=${MODEL:-outputs/s28/val/image_finetune_act1-4_shift0.5_h0.06_s0/model.pt}
N=${NAME:-s28shift}
OUT=outputs/s28/nav_val
MAP=outputs/s28/maps/val_$N
BANK=outputs/s28/maps/val_oracle
DENSE=outputs/s28/maps/val_oracle_every3
[[ -f $MAP/graph.json ]] || "$PY" -m vint_adapt task=topomap env=val checkpoint=$M logger.wandb=false hydra.run.dir=$MAP
[[ -f $BANK/graph.json ]] || "$PY" -m vint_adapt task=topomap env=val graph.distance=oracle logger.wandb=false \
  hydra.run.dir=$BANK
[[ -f $DENSE/graph.json ]] || "$PY" -m vint_adapt task=topomap env=val graph.distance=oracle graph.node_every=3 \
  logger.wandb=false hydra.run.dir=$DENSE
variants=("pixels task=navigate topomap=$MAP graph.localize=pixels"
          "oracle task=navigate topomap=$MAP graph.localize=oracle"
          "route task=navigate topomap=$MAP graph.mode=route graph.localize=oracle graph.node_every=3"
          "explore task=explore topomap=$BANK"
          "direct task=navigate topomap=$MAP graph.mode=direct"
          "dense_pixels task=navigate topomap=$DENSE graph.localize=pixels"
          "dense_oracle task=navigate topomap=$DENSE graph.localize=oracle")
[[ -n ${HEAD:-} ]] && variants+=("model task=navigate topomap=$MAP")
for variant in "${variants[@]}"; do
  set -- $variant; name=$1; shift
  [[ -f $OUT/${N}_$name/summary.json ]] && continue
  "$PY" -m vint_adapt "$@" env=val checkpoint=$M eval.episodes=10 eval.reroute=true logger.wandb=false \
    hydra.run.dir=$OUT/${N}_$name
done
