#!/usr/bin/env bash
# Session 29 (issue 18, in-lane): the controller's look-ahead swept on val for session 28's shifted image policy
# (seed 0, evaluation only, 50 episodes): eval.lookahead_min (m) and eval.lookahead_time (s); its own table
# results/table_session29_val_lookahead.csv. Run from the repository root after results/session28/val_rows.sh.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
M=outputs/s28/val/image_finetune_act1-4_shift0.5_h0.06_s0/model.pt
for la in "3.0 0.5" "2.0 0.3" "3.0 0.3" "4.0 0.8" "3.0 0.8"; do
  set -- $la
  "$PY" -m vint_adapt task=evaluate checkpoint=$M env=val eval.episodes=50 eval.goal_horizon_s=0.75 \
    eval.lookahead_min=$1 eval.lookahead_time=$2 logger.wandb=false \
    hydra.run.dir=outputs/s29/val_lookahead/image_shift_s0_la$1_t$2
done
# the results table keys rows by recipe, and these share one: the sweep's own small table
"$PY" - <<'PY'
import json, pathlib
import pandas as pd
rows = []
for job in sorted(pathlib.Path("outputs/s29/val_lookahead").glob("image_shift_s0_la*")):
    e = json.loads((job / "summary.json").read_text())["evaluation"]
    rows.append(dict(job_dir=str(job), lookahead_min=e["settings"]["lookahead_min"],
                     lookahead_time=e["settings"]["lookahead_time"], episodes=e["episodes"],
                     success=e["success"], in_lane=e["in_lane"], offroad_rate=e["offroad_rate"]))
pd.DataFrame(rows).to_csv("results/table_session29_val_lookahead.csv", index=False, float_format="%.4f")
PY
