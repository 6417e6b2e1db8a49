#!/usr/bin/env bash
# The reproduction study at the scale this 2-core CPU carries (see results/README.md for the figures).
# 1. pretrain a ViNT from scratch on the three source towns;
# 2. adapt / fine-tune it on small target-town datasets, and train the same architecture from scratch on them;
# 3. every job evaluates itself in closed loop in the held-out test town (eval.env=test, fixed seeds);
# 4. collect the sweep into results/table.csv (the notebook turns it into the table and plot).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
PY="$VINT_ADAPT_PY"
STUDY="${STUDY_DIR:-outputs/study}"
SIZES="${SIZES:-0.02,0.05}"
EPISODES="${EPISODES:-5}"
COMMON="data.pool_hours=0.05 trainer.max_epochs=3 eval.episodes=$EPISODES logger.wandb=false trainer.enable_progress_bar=false"

"$PY" -m vint_adapt task=pretrain data.pool_hours=0.06 trainer.max_epochs=3 logger.wandb=false \
    trainer.enable_progress_bar=false hydra.run.dir="$STUDY/pretrain"
BACKBONE="$STUDY/pretrain/model.pt"

"$PY" -m vint_adapt -m task=gps_adapt,command_adapt,image_finetune data.hours="$SIZES" $COMMON \
    backbone.checkpoint="$BACKBONE" hydra.sweep.dir="$STUDY/adapt"
"$PY" -m vint_adapt -m task=scratch task.goal=position adapter.name=gps data.hours="$SIZES" $COMMON \
    hydra.sweep.dir="$STUDY/scratch_gps"
"$PY" -m vint_adapt -m task=scratch data.hours="$SIZES" $COMMON hydra.sweep.dir="$STUDY/scratch_image"

"$PY" -m vint_adapt.results "$STUDY" --out results/table.csv
