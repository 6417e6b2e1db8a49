#!/usr/bin/env bash
# Session 21 (issue 18), val town, seed 0, 4 target trajectories, 20 episodes: the image recipe at scratch's
# optimiser (lr 5e-4, cosine, half-epoch warmup) on the shipped backbone, and scratch with the same image-goal
# settings (results/table_session21_val.csv). Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
IMAGE="data.hours=0.06 data.max_dist_cat=8 data.max_action_distance=5 eval.goal_horizon_s=0.75"
"$PY" -m vint_adapt +study=s8_adapt seed=0 task=image_finetune $IMAGE optim.lr=5e-4 optim.schedule=cosine \
  optim.warmup_epochs=0.5 hydra.run.dir=outputs/s21/val/image_finetune_act1-4_lr5e-4_cos_s0
"$PY" -m vint_adapt +study=s8_adapt seed=0 task=scratch task.goal=image $IMAGE \
  hydra.run.dir=outputs/s21/val/scratch_image_act1-4_s0
"$PY" -m vint_adapt.results outputs/s21/val --out results/table_session21_val.csv
