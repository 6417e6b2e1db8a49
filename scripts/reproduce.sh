#!/usr/bin/env bash
# The reproduction study at the scale a 2-core CPU carries in about an hour (results/README.md has the
# figures, hardware and wall times). Every training job evaluates itself in closed loop in the held-out
# `test` town (eval.env=test, 5 episodes from fixed seeds 1000..1004).
#   1. pretrain a ViNT from scratch on the three source towns (0.06 h each, 3 epochs);
#   2. adapt / fine-tune it on small target-town datasets (0.02 and 0.04 h out of a 0.05 h pool whose
#      train split holds 0.043 h), and train the
#      same architecture from scratch on the same data;
#   3. collect everything into results/table.csv and run the analysis notebook.
# Larger studies: raise data.pool_hours, the data.hours lists and trainer.max_epochs; add seed=0,1,2.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
PY="$VINT_ADAPT_PY"
STUDY="${STUDY_DIR:-outputs/study}"
COMMON="data.pool_hours=0.05 trainer.max_epochs=3 eval.episodes=5 logger.wandb=false trainer.enable_progress_bar=false"

"$PY" -m vint_adapt task=pretrain data.pool_hours=0.06 trainer.max_epochs=3 logger.wandb=false \
    trainer.enable_progress_bar=false hydra.run.dir="$STUDY/pretrain"
B="$STUDY/pretrain/model.pt"

# (the session's study ran these as separate sweeps per method and size; the jobs are the same)
"$PY" -m vint_adapt -m task=gps_adapt,image_finetune data.hours=0.02,0.04 $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/adapt"
"$PY" -m vint_adapt -m task=gps_adapt task.freeze=[backbone] data.hours=0.02 $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/gps_frozen"
"$PY" -m vint_adapt -m task=command_adapt data.hours=0.04 $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/command"
"$PY" -m vint_adapt -m task=scratch task.goal=position adapter.name=gps data.hours=0.02,0.04 $COMMON hydra.sweep.dir="$STUDY/scratch_gps"
"$PY" -m vint_adapt -m task=scratch data.hours=0.02,0.04 $COMMON hydra.sweep.dir="$STUDY/scratch_image"
"$PY" -m vint_adapt task=evaluate policy=oracle env=test eval.episodes=5 logger.wandb=false hydra.run.dir="$STUDY/oracle"
"$PY" -m vint_adapt task=evaluate policy=straight env=test eval.episodes=5 logger.wandb=false hydra.run.dir="$STUDY/straight"

mkdir -p results
"$PY" -m vint_adapt.results "$STUDY" --out results/table.csv --plot --notebook
