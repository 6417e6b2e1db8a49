#!/usr/bin/env bash
# Session 21 (issue 19), val town, session 20's image model (image_finetune on the shipped backbone, 4 target
# trajectories, seed 0; made by results/session20/test_rows.sh): the official chain with a node every 3 frames
# (the policy's goal spacing), localised by the distance head and by the pose, 10 episodes of >= 300 m; the val
# map of that model and its localisation replayed on another val collection (seed 1) with the window rule and
# the belief filter, for that model's distance head and the shipped backbone's (results/session21/replay_*.json).
# Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
M=outputs/s20/test/image_finetune_act1-4_h0.06_s0/model.pt
for localize in model oracle; do
  "$PY" -m vint_adapt task=navigate env=val graph.mode=route graph.localize=$localize graph.node_every=3 \
    graph.close_threshold=2 checkpoint=$M eval.episodes=10 logger.wandb=false \
    hydra.run.dir=outputs/s21/nav_val/s20img_route_n3_$localize
done
"$PY" -m vint_adapt task=topomap env=val checkpoint=$M logger.wandb=false hydra.run.dir=outputs/s21/maps/val_s20img
"$PY" -m vint_adapt task=collect env=val data.pool_hours=0.1 data.collect_seed=1 logger.wandb=false \
  hydra.run.dir=outputs/s21/collect_val_seed1
drives=$(ls -d .cache/datasets/val_0.1h_seed1_* | head -n 1)
for model in "s20img $M" "source80 vint_adapt/weights/vint_source80.pt"; do
  set -- $model
  "$PY" -m vint_adapt.navigation.replay outputs/s21/maps/val_s20img --checkpoint $2 --drives "$drives" --every 8 \
    --variants window belief belief:temperature=4 belief:temperature=8 --out results/session21/replay_val_$1_seed1.json
done
