#!/usr/bin/env bash
# Session 23 (issue 19): does pretraining with cross-drive image goals give the distance head place information
# across drives? The shipped backbone trained on 2,000 steps with data.cross_drive=0.5 in the source towns
# (+experiment=s23_pretrain_xdrive), then both heads, zero-shot, localising on session 21's val map
# (outputs/s21/maps/val_s20img, made by results/session21/nav_val.sh) over the 6 drives of another val
# collection (seed 1): results/session23/replay_val_{shipped,xdrive_pretrain}.json.
# Run from the repository root, after results/session21/nav_val.sh.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
"$PY" -m vint_adapt -m +experiment=s23_pretrain_xdrive task.resume=auto
drives=$(ls -d .cache/datasets/val_0.1h_seed1_* | head -n 1)
for model in "xdrive_pretrain outputs/s23/pretrain_xdrive/model.pt" "shipped vint_adapt/weights/vint_source80.pt"; do
  set -- $model
  "$PY" -m vint_adapt.navigation.replay outputs/s21/maps/val_s20img --checkpoint $2 --drives "$drives" --every 8 \
    --variants window belief belief:temperature=4 belief:temperature=8 --out results/session23/replay_val_$1.json
done
