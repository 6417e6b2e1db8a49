#!/usr/bin/env bash
# The reproduction study at the scale a 2-core CPU carries in about two hours (results/README.md has the
# figures, hardware and wall times). Every training job evaluates itself in closed loop in the held-out
# `test` town (eval.env=test, 10 episodes from the fixed seeds 1000..1009).
#   1. pretrain a ViNT from scratch on the three source towns (0.2 h each, 6 epochs);
#   2. adapt / fine-tune it on target-town datasets of 0.02 and 0.06 h (whole trajectories out of a
#      0.1 h pool whose train split holds 0.09 h), and train the same architecture from scratch on the same data;
#   3. collect everything into results/table.csv and run the analysis notebook.
# Larger studies: raise data.pool_hours, the data.hours lists and trainer.max_epochs; add seed=0,1,2.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
PY="$VINT_ADAPT_PY"
STUDY="${STUDY_DIR:-outputs/study2}"
SIZES="${SIZES:-0.02,0.06}"
COMMON="env=target data.pool_hours=0.1 trainer.max_epochs=8 eval.episodes=10 logger.wandb=false trainer.enable_progress_bar=false"

"$PY" -m vint_adapt task=pretrain data.pool_hours=0.2 trainer.max_epochs=6 logger.wandb=false \
    trainer.enable_progress_bar=false hydra.run.dir="$STUDY/pretrain"
B="$STUDY/pretrain/model.pt"

# positions: the GPS adapter on the pretrained ViNT (whole model, or adapter only) against scratch
"$PY" -m vint_adapt -m task=gps_adapt data.hours=$SIZES $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/gps_adapt"
"$PY" -m vint_adapt -m task=scratch task.goal=position adapter.name=gps data.hours=$SIZES $COMMON hydra.sweep.dir="$STUDY/scratch_gps"
"$PY" -m vint_adapt -m task=gps_adapt task.freeze=[backbone] data.hours=$SIZES $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/gps_frozen"
# images: fine-tuning (whole model, frozen encoders) against scratch
"$PY" -m vint_adapt -m task=image_finetune data.hours=$SIZES $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/image_finetune"
"$PY" -m vint_adapt -m task=scratch data.hours=$SIZES $COMMON hydra.sweep.dir="$STUDY/scratch_image"
"$PY" -m vint_adapt -m task=frozen_encoder data.hours=$SIZES $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/frozen_encoder"
# routing commands
"$PY" -m vint_adapt -m task=command_adapt data.hours=$SIZES $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/command_adapt"
"$PY" -m vint_adapt -m task=scratch task.goal=routing adapter.name=command data.hours=$SIZES $COMMON hydra.sweep.dir="$STUDY/scratch_command"
# reference policies on the same routes
"$PY" -m vint_adapt task=evaluate policy=oracle env=test eval.episodes=10 logger.wandb=false hydra.run.dir="$STUDY/oracle"
"$PY" -m vint_adapt task=evaluate policy=straight env=test eval.episodes=10 logger.wandb=false hydra.run.dir="$STUDY/straight"

mkdir -p results
"$PY" -m vint_adapt.results "$STUDY" --out results/table.csv --plot --notebook
