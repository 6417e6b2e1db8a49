#!/usr/bin/env bash
# session 18: the shipped backbone zero-shot in the val town's roads drawn in three source looks, and in source towns
cd "$(dirname "$0")/../.."
export SDL_VIDEODRIVER=offscreen OMP_NUM_THREADS=1
for look in generated:0 generated:5 generated:12; do
  .venv/bin/python -m vint_adapt.evaluation.offset_probe vint_adapt/weights/vint_source40.pt --town val --look-from $look \
    --points 15 --out results/session18/look_from_val_${look/:/}.json
done
for town in generated:0 generated:5; do
  .venv/bin/python -m vint_adapt.evaluation.offset_probe vint_adapt/weights/vint_source40.pt --town $town --points 15 \
    --out results/session18/zero_shot_${town/:/}.json
done
