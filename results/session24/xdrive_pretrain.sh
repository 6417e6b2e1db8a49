#!/usr/bin/env bash
# Sessions 23-24 (issue 19): does pretraining with cross-drive image goals give the distance head place
# information across drives? The shipped backbone trained on 2,000 steps with data.cross_drive=0.5 in the source
# towns (+experiment=s23_pretrain_xdrive), then both heads, zero-shot, localising on the val map of the shipped
# backbone (a node every 8 frames of the val collection's train split, shortcut edges from the shipped distance
# head) over the 6 drives of another val collection (seed 1), results/session24/replay_val_{shipped,xdrive_pretrain}.json,
# and over the map's own held-out drive, which stays on the mapped roads (replay_val_heldout_*.json); beside
# them the no-model pixel baseline (replay_val_pixels*.json, replay_val_heldout_pixels.json).
# Run from the repository root; the session ran the pretraining beside another job (one thread each).
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
"$PY" -m vint_adapt -m +experiment=s23_pretrain_xdrive task.resume=auto
"$PY" -m vint_adapt task=topomap env=val checkpoint=vint_adapt/weights/vint_source80.pt logger.wandb=false \
  hydra.run.dir=outputs/s24/maps/val_source80
"$PY" -m vint_adapt task=collect env=val data.pool_hours=0.1 data.collect_seed=1 logger.wandb=false \
  hydra.run.dir=outputs/s24/collect_val_seed1
drives=$(ls -d .cache/datasets/val_0.1h_seed1_* | head -n 1)
for model in "xdrive_pretrain outputs/s23/pretrain_xdrive/model.pt" "shipped vint_adapt/weights/vint_source80.pt"; do
  set -- $model
  "$PY" -m vint_adapt.navigation.replay outputs/s24/maps/val_source80 --checkpoint $2 --drives "$drives" --every 8 \
    --variants window belief belief:temperature=4 belief:temperature=8 --out results/session24/replay_val_$1.json
done
"$PY" -m vint_adapt.navigation.replay outputs/s24/maps/val_source80 --checkpoint pixels --drives "$drives" --every 8 \
  --variants window belief:temperature=8 --out results/session24/replay_val_pixels.json
"$PY" -m vint_adapt.navigation.replay outputs/s24/maps/val_source80 --checkpoint pixels --drives "$drives" --every 8 \
  --radius 1000 --variants window --out results/session24/replay_val_pixels_global.json
for model in "xdrive_pretrain outputs/s23/pretrain_xdrive/model.pt" "shipped vint_adapt/weights/vint_source80.pt" "pixels pixels"; do
  set -- $model
  "$PY" -m vint_adapt.navigation.replay outputs/s24/maps/val_source80 --checkpoint $2 --every 4 \
    --variants window belief belief:temperature=4 belief:temperature=8 --out results/session24/replay_val_heldout_$1.json
done
