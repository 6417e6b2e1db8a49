#!/usr/bin/env bash
# Session 34 (issue 18, in-lane): the waypoint controller tracking the weighted mean of the last 5 predictions
# (eval.waypoint_ensemble=5, a prediction j steps old weighing eval.waypoint_ensemble_decay**j: 0.7, and 1.0 =
# all alike; vint_adapt/evaluation/controller.py), evaluation only, on the val town's 50 episodes of each
# vint_source240 val model of results/session32/val_adapted.sh (images seeds 0-1 with their recipe's 0.75 s goal
# lead, routing and GPS seed 0), against their own evaluations.
# Run from the repository root after results/session32/val_adapted.sh.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
IN=outputs/s32/val
OUT=outputs/s34/val_ensemble
for setting in "5 0.7" "5 1.0"; do
  read -r keep decay <<< "$setting"
  for row in "towns240_image_finetune_act1-4_shift0.5_tau0.3_h0.06_s1 eval.goal_horizon_s=0.75" \
             "towns240_image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0 eval.goal_horizon_s=0.75" \
             "towns240_command_adapt_shift0.5_h0.06_s0" "towns240_gps_frozen_encoder_h0.06_s0"; do
    read -r name extra <<< "$row"
    out=$OUT/${name}_ens${keep}_d$decay
    # shellcheck disable=SC2086  # the row's extra overrides are its words
    [[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate checkpoint=$IN/$name/model.pt env=val \
      eval.episodes=50 eval.waypoint_ensemble=$keep eval.waypoint_ensemble_decay=$decay $extra logger.wandb=false \
      hydra.run.dir=$out
  done
done
