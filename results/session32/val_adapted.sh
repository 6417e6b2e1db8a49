#!/usr/bin/env bash
# Session 32 (issue 18, shipping): the adapted val rows on the 240-town candidate (+experiment=
# s32_pretrain_shift_towns240, outputs/s32/pretrain_shift_towns240; val zero-shot 0.857 against the shipped 0.606),
# seed 0, 4 target trajectories, 50 val episodes, the recipes and episodes of session 31's rows on vint_source120
# (results/session31/val_backbone.sh): images (image_finetune + shift 0.5 + 0.3 s return; 0.975), routing
# (command_adapt + shift 0.5; 0.901) and GPS (gps_frozen_encoder; 0.985), and the image row's seed 1 (run in
# session 33; vint_source120's 0.951, seeds 0-1 0.963). Stream "a" runs the image rows, "b" GPS then routing (one
# core each); no argument runs all.
# Run from the repository root after the pretraining.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../adapted_val_rows.sh"
NEW=outputs/s32/pretrain_shift_towns240/model.pt
stream=${1:-all}
if [[ $stream != b ]]; then
  val_image_row $NEW outputs/s32/val towns240 0
  val_image_row $NEW outputs/s32/val towns240 1
fi
if [[ $stream != a ]]; then
  val_gps_row $NEW outputs/s32/val towns240
  val_routing_row $NEW outputs/s32/val towns240
fi
