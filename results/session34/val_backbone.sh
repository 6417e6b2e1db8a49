#!/usr/bin/env bash
# Session 34 (issue 18): the fourth stage, +experiment=s33_pretrain_shift_towns360 (vint_source240's fp32 model +
# 3,000 steps on 360 towns, 45 h), against vint_source240 on the val town: zero-shot with image goals (the 50
# episodes of results/session32/val_backbone.sh: vint_source240's fp32 model 0.857 / 0.436), then, as it passed,
# session 31's three adapted val rows on it (results/adapted_val_rows.sh: images seeds 0-1, GPS, routing; the
# shipped backbone's rows in results/table_session32_val.csv). `$0 a` runs the image rows only, `$0 b` the GPS and
# routing rows, `$0 c` (as routing fell at seed 0: 0.964 -> 0.896) routing at seed 1 on both backbones; each skips
# what is done. Run from the repository root after the pretraining.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../adapted_val_rows.sh"
NEW=outputs/s33/pretrain_shift_towns360/model.pt
OUT=outputs/s34/val
stream=${1:-all}
out=$OUT/zero_shot_pretrain_shift_towns360
[[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate checkpoint=$NEW env=val eval.episodes=50 \
  logger.wandb=false hydra.run.dir=$out
if [[ $stream != b ]]; then
  val_image_row $NEW $OUT towns360 0
  val_image_row $NEW $OUT towns360 1
fi
if [[ $stream == all || $stream == b ]]; then
  val_gps_row $NEW $OUT towns360
  val_routing_row $NEW $OUT towns360
fi
if [[ $stream == all || $stream == c ]]; then
  val_routing_row $NEW $OUT towns360 1
  val_routing_row outputs/s32/pretrain_shift_towns240/model.pt $OUT towns240 1
fi
