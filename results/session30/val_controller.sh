#!/usr/bin/env bash
# Session 30 (issue 18, in-lane): the controller's curve speed swept on val for the session-29 image policy
# (+experiment=s29_val_image_recovery, seed 0; evaluation only, 50 episodes): eval.max_lateral_accel (m/s^2, the
# town's 2.5 by default), which caps the speed by the curvature of the predicted waypoints. Why: the policy's far
# waypoints under-turn (open loop -0.4 m at the fifth on curves), so it takes curves at 6.5-6.8 m/s where the oracle
# waypoints take them at 5.6, and it sits 0.4 m inside them. Its own table results/table_session30_val_controller.csv.
# Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
M=${MODEL:-outputs/s29/val/image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt}
for accel in ${ACCELS:-1.5 1.0}; do
  out=outputs/s30/val_controller/image_tau0.3_s0_accel$accel
  [[ -f $out/summary.json ]] && continue
  "$PY" -m vint_adapt task=evaluate checkpoint=$M env=val eval.episodes=50 eval.goal_horizon_s=0.75 \
    eval.max_lateral_accel=$accel logger.wandb=false hydra.run.dir=$out
done
