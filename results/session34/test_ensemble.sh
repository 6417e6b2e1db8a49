#!/usr/bin/env bash
# Session 34 (issue 18, in-lane): the waypoint controller's temporal ensembling chosen on val
# (results/session34/val_ensemble.sh: eval.waypoint_ensemble=5, eval.waypoint_ensemble_decay=0.7), evaluation
# only, once in the held-out test town on the 50 episodes of the test rows it is compared with: the image and
# routing models adapted from vint_source240 (+experiment=s33_test_source240_image/_routing, 4 target
# trajectories, seeds 0-2) and their scratch rows (outputs/s29/test, outputs/s28/test), then the GPS rows. Each
# skipped once done. Run from the repository root after those test rows.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
DECAY=${DECAY:-0.7}
OUT=outputs/s34/test_ensemble
rows=()
for s in 0 1 2; do
  rows+=("outputs/s33/test/source240_image_finetune_image_act1-4_shift0.5_tau0.3_h0.06_s$s eval.goal_horizon_s=0.75"
         "outputs/s29/test/scratch_image_act1-4_shift0.5_tau0.3_h0.06_s$s eval.goal_horizon_s=0.75"
         "outputs/s33/test/source240_command_adapt_routing_shift0.5_h0.06_s$s"
         "outputs/s28/test/scratch_routing_shift0.5_h0.06_s$s")
done
for s in 0 1 2; do rows+=("outputs/s33/test/source240_gps_frozen_encoder_h0.06_s$s"); done
for row in "${rows[@]}"; do
  read -r job extra <<< "$row"
  out=$OUT/$(basename "$job")_ens5_d$DECAY
  # shellcheck disable=SC2086  # the row's extra overrides are its words
  [[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate checkpoint=$job/model.pt env=test eval.episodes=50 \
    eval.waypoint_ensemble=5 eval.waypoint_ensemble_decay=$DECAY $extra logger.wandb=false hydra.run.dir=$out
done
"$PY" -m vint_adapt.results $OUT --out results/table_session34_test_ensemble.csv
