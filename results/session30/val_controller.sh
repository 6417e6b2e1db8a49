#!/usr/bin/env bash
# Session 30 (issue 18, in-lane): the controller's curve speed swept on val for the session-29 image policy
# (+experiment=s29_val_image_recovery, seed 0; evaluation only, 50 episodes): eval.max_lateral_accel (m/s^2, the
# town's 2.5 by default), which caps the speed by the curvature of the predicted waypoints. Why: the policy's far
# waypoints under-turn (open loop -0.4 m at the fifth on curves), so it takes curves at 6.5-6.8 m/s where the oracle
# waypoints take them at 5.6, and it sits 0.4 m inside them. Its own table results/table_session30_val_controller.csv,
# with the model's own evaluation (the default 2.5) as the first row.
# Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
M=${MODEL:-outputs/s29/val/image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt}
for accel in ${ACCELS:-1.5}; do
  out=outputs/s30/val_controller/image_tau0.3_s0_accel$accel
  [[ -f $out/summary.json ]] && continue
  "$PY" -m vint_adapt task=evaluate checkpoint=$M env=val eval.episodes=50 eval.goal_horizon_s=0.75 \
    eval.max_lateral_accel=$accel logger.wandb=false hydra.run.dir=$out
done
"$PY" - "$M" <<'PY'
import json, pathlib, sys
import pandas as pd
keys = ["success", "in_lane", "offroad_rate", "curve_in_lane", "curve_outward_offset", "curve_speed_mean",
        "straight_in_lane", "junction_in_lane"]
jobs = [pathlib.Path(sys.argv[1]).parent, *sorted(pathlib.Path("outputs/s30/val_controller").glob("image_tau0.3_s0_accel*"))]
rows = []
for job in jobs:
    e = json.loads((job / "summary.json").read_text())["evaluation"]
    rows.append(dict(job_dir=str(job), max_lateral_accel=e["settings"].get("max_lateral_accel") or 2.5,
                     episodes=e["episodes"], **{k: e[k] for k in keys}))
pd.DataFrame(rows).to_csv("results/table_session30_val_controller.csv", index=False, float_format="%.4f")
PY
