#!/usr/bin/env bash
# Session 31 (issue 18, shipping): the adapted val rows on session 30's zero-shot candidate
# (+experiment=s30_pretrain_shift_tau, outputs/s30/pretrain_shift_tau; val zero-shot 0.606 against the shipped
# 0.308), seed 0 unless said, 4 target trajectories, 50 val episodes: the image recipe of the test rows
# (image_finetune + shift 0.5 + 0.3 s return, seeds 0-1; shipped backbone: outputs/s29/val 0.942 / 0.935), the
# routing recipe (command_adapt + shift 0.5; shipped 0.900, outputs/s28/val) and GPS (the frozen-encoder recipe;
# shipped 0.984, outputs/s29/val), and zero-shot at the image rows' 0.75 s goal lead. Stream "a" or "b" runs half
# of them (one core each); no argument runs all and writes results/table_session31_val.csv.
# Run from the repository root after the pretraining.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../adapted_val_rows.sh"
NEW=outputs/s30/pretrain_shift_tau/model.pt
stream=${1:-all}
if [[ $stream != b ]]; then
  val_image_row $NEW outputs/s31/val tau3k 0
  val_routing_row $NEW outputs/s31/val tau3k
fi
if [[ $stream != a ]]; then
  val_gps_row $NEW outputs/s31/val tau3k
  val_image_row $NEW outputs/s31/val tau3k 1
  # zero-shot with the goal given 0.75 s ahead (the image rows' lead) instead of the zero-shot rows' 1.5 s
  out=outputs/s31/val/zero_shot_shift_tau3k_lead0.75
  [[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate checkpoint=$NEW env=val eval.episodes=50 \
    eval.goal_horizon_s=0.75 logger.wandb=false hydra.run.dir=$out
fi
# the table, once both streams are done
if [[ $stream == all ]]; then
  "$PY" -m vint_adapt.results outputs/s31/val --out results/table_session31_val.csv
fi
