#!/usr/bin/env bash
# Session 23 (issue 18's image goals / issue 19): the third val seed of session 22's cross-drive comparison
# (results/session22/xdrive_val.sh ran seeds 0-1): the image recipe (image_finetune on the shipped backbone,
# 4 target trajectories, session 17's goal settings) with data.cross_drive=0.5 and without, seed 2, 20 val
# episodes each: outputs/s23/val/image_finetune[_xdrive0.5]_s2, results/table_session23_val.csv.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
IMAGE="+study=s8_adapt task=image_finetune data.hours=0.06 data.max_dist_cat=8 data.max_action_distance=5
  eval.goal_horizon_s=0.75 task.skip_done=true task.resume=auto"
seed=2
"$PY" -m vint_adapt $IMAGE seed=$seed data.cross_drive=0.5 hydra.run.dir=outputs/s23/val/image_finetune_xdrive0.5_s$seed
"$PY" -m vint_adapt $IMAGE seed=$seed hydra.run.dir=outputs/s23/val/image_finetune_s$seed
"$PY" -m vint_adapt.results outputs/s23/val --out results/table_session23_val.csv
