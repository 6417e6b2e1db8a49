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
NEW=outputs/s30/pretrain_shift_tau/model.pt
stream=${1:-all}
image_row() {  # seed
  "$PY" -m vint_adapt -m +experiment=s29_val_image_recovery seed=$1 backbone.checkpoint=$NEW \
    hydra.sweep.dir=outputs/s31/val hydra.sweep.subdir=tau3k_image_finetune_act1-4_shift0.5_tau0.3_h0.06_s$1 \
    task.skip_done=true
}
if [[ $stream != b ]]; then
  image_row 0
  "$PY" -m vint_adapt -m +experiment=s28_val_routing_shift data.lateral_shift=0.5 backbone.checkpoint=$NEW \
    hydra.sweep.dir=outputs/s31/val hydra.sweep.subdir=tau3k_command_adapt_shift0.5_h0.06_s0 task.skip_done=true
fi
if [[ $stream != a ]]; then
  "$PY" -m vint_adapt +study=s8_adapt seed=0 task=gps_frozen_encoder eval.episodes=50 backbone.checkpoint=$NEW \
    hydra.run.dir=outputs/s31/val/tau3k_gps_frozen_encoder_h0.06_s0 task.skip_done=true
  image_row 1
  # zero-shot with the goal given 0.75 s ahead (the image rows' lead) instead of the zero-shot rows' 1.5 s
  out=outputs/s31/val/zero_shot_shift_tau3k_lead0.75
  [[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate checkpoint=$NEW env=val eval.episodes=50 \
    eval.goal_horizon_s=0.75 logger.wandb=false hydra.run.dir=$out
fi
# the table, once both streams are done
if [[ $stream == all ]]; then
  "$PY" -m vint_adapt.results outputs/s31/val --out results/table_session31_val.csv
fi
