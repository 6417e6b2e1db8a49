#!/usr/bin/env bash
# Session 35 (issue 18, in-lane; diagnostics, no setting chosen): on the val town's 50 episodes, evaluation only,
# the vint_source240 image models of results/session32/val_adapted.sh (seeds 0-1, their recipe's 0.75 s goal
# lead) as
#   - a "soup": the mean of the two seeds' weights (BatchNorm statistics averaged too), one model;
#   - seed 0 driven at the speed its waypoints' spacing says (+eval_probe=waypoint_speed);
# and the two references on the same episodes: the oracle (the route's waypoints through the same controller)
# and the autopilot (the data collector). Table: results/table_session35_val.csv.
# Run from the repository root after results/session32/val_adapted.sh.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
IN=outputs/s32/val/towns240_image_finetune_act1-4_shift0.5_tau0.3_h0.06_s
OUT=outputs/s35/val
[[ -f outputs/s35/soup_image_val_s01/model.pt ]] || "$PY" -c 'import sys
from vint_adapt.checkpoint import average_checkpoints
average_checkpoints(sys.argv[1], sys.argv[2:])' outputs/s35/soup_image_val_s01/model.pt "${IN}0/model.pt" "${IN}1/model.pt"
run() {  # <out name> <overrides...>
  local out=$OUT/$1; shift
  [[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate env=val eval.episodes=50 "$@" logger.wandb=false \
    hydra.run.dir="$out"
}
run soup_image_s01 checkpoint=outputs/s35/soup_image_val_s01/model.pt eval.goal_horizon_s=0.75
run wpspeed_image_s0 checkpoint=${IN}0/model.pt eval.goal_horizon_s=0.75 +eval_probe=waypoint_speed
run oracle policy=oracle
run autopilot policy=autopilot
# the session's val table, with results/session35/val_steps.sh's rows
"$PY" -m vint_adapt.results $OUT --out results/table_session35_val.csv
