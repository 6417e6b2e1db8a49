#!/usr/bin/env bash
# Session 30 (issue 18, zero-shot): the continued pretraining with the shift's quicker return
# (+experiment=s30_pretrain_shift_tau, outputs/s30/pretrain_shift_tau) driven zero-shot with image goals on the val
# town (50 episodes), against session 29's two backbones on the same episodes (outputs/s29/val/zero_shot_*,
# results/session29/val_backbone.sh). Run from the repository root after the pretraining.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
out=outputs/s30/val/zero_shot_shift_tau3k
[[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate checkpoint=outputs/s30/pretrain_shift_tau/model.pt \
  env=val eval.episodes=50 logger.wandb=false hydra.run.dir=$out
# then, as it reached issue 18's zero-shot target on val, once in the held-out test town (its own table: the
# backbone is not shipped, so it stays out of results/shipped)
out=outputs/s30/test_zero_shot/zero_shot_shift_tau3k
[[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate checkpoint=outputs/s30/pretrain_shift_tau/model.pt \
  env=test eval.episodes=50 logger.wandb=false hydra.run.dir=$out
"$PY" -m vint_adapt.results outputs/s30/test_zero_shot --out results/table_session30_zero_shot.csv
