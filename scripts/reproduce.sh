#!/usr/bin/env bash
# The reproduction study at CPU scale, block by block (results/README.md has the figures, hardware and times).
# From session 6 on every block is an experiment config: `python -m vint_adapt -m +experiment=<name>` runs
# it, and tests/test_experiments.py composes every job of every experiment. Sessions 2-5 (below, first) are
# kept as the commands that made their rows; they ran earlier collectors and defaults (goals at cruise pace),
# so re-running them today gives today's numbers, not the committed ones.
#   2-5. pretrain a ViNT on the three hand-made source towns (0.2 h each, 6 epochs, ~2,050 steps); adapt it on
#        target data (0.02 / 0.06 h requested, whole 60 s trajectories of a 0.1 h pool), scratch on the same
#        data, 800 AdamW steps of batch 16 each; 50-episode evaluations in the test town.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
PY="$VINT_ADAPT_PY"
STUDY="${STUDY_DIR:-outputs/study2}"
COMMON="env=target data.pool_hours=0.1 trainer.max_epochs=1000 trainer.max_steps=800 trainer.check_val_every_n_epoch=10 eval.episodes=10 logger.wandb=false trainer.enable_progress_bar=false"

"$PY" -m vint_adapt task=pretrain data.pool_hours=0.2 trainer.max_epochs=6 logger.wandb=false \
    trainer.enable_progress_bar=false hydra.run.dir="$STUDY/pretrain"
B="$STUDY/pretrain/model.pt"

# positions: the GPS adapter on the pretrained ViNT (adapter only, or the whole model) against scratch
"$PY" -m vint_adapt -m task=gps_adapt 'task.freeze=[backbone]' optim.lr=1e-3 data.hours=0.02,0.06 $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/gps_frozen"
"$PY" -m vint_adapt -m task=gps_adapt data.hours=0.02 $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/gps_adapt"
"$PY" -m vint_adapt -m task=scratch task.goal=position adapter.name=gps data.hours=0.02 $COMMON hydra.sweep.dir="$STUDY/scratch_gps"
# seeds 1 and 2 of the positions comparison at 0.02 h
for seed in 1 2; do
    "$PY" -m vint_adapt task=scratch task.goal=position adapter.name=gps seed=$seed data.hours=0.02 $COMMON hydra.run.dir="$STUDY/seeds/scratch_gps_s$seed"
    "$PY" -m vint_adapt task=gps_adapt 'task.freeze=[backbone]' optim.lr=1e-3 seed=$seed data.hours=0.02 $COMMON backbone.checkpoint="$B" hydra.run.dir="$STUDY/seeds/gps_frozen_s$seed"
done
# routing commands: the command adapter on the frozen backbone
"$PY" -m vint_adapt -m task=command_adapt 'task.freeze=[backbone]' optim.lr=1e-3 data.hours=0.02,0.06 $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/command_frozen"
# images: frozen visual encoders (ViNT-FE) against scratch
"$PY" -m vint_adapt -m task=frozen_encoder data.hours=0.02,0.06 $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/frozen_encoder"
"$PY" -m vint_adapt -m task=scratch data.hours=0.02 $COMMON hydra.sweep.dir="$STUDY/scratch_image"
# short budget: the recipes' 8 epochs of whole-model fine-tuning
SHORT="env=target data.pool_hours=0.1 trainer.max_epochs=8 eval.episodes=10 logger.wandb=false trainer.enable_progress_bar=false"
"$PY" -m vint_adapt -m task=gps_adapt,image_finetune data.hours=0.02 $SHORT backbone.checkpoint="$B" hydra.sweep.dir="outputs/study2_short"
# reference policies on the same routes
"$PY" -m vint_adapt task=evaluate policy=oracle env=test eval.episodes=10 logger.wandb=false hydra.run.dir="$STUDY/oracle"
"$PY" -m vint_adapt task=evaluate policy=straight env=test eval.episodes=10 logger.wandb=false hydra.run.dir="$STUDY/straight"

# session 3: 50-episode re-evaluations of the models above (the table keeps, per model, the evaluation with
# the most episodes), and whole-model adaptation at other lrs, image fine-tuning and the routing baseline
S3="${STUDY3_DIR:-outputs/study3}"
E50="env=test eval.episodes=50 logger.wandb=false"
COMMON50="${COMMON/eval.episodes=10/eval.episodes=50}"
for job in scratch_gps/0 seeds/scratch_gps_s1 seeds/scratch_gps_s2 gps_frozen/0 gps_frozen/1 seeds/gps_frozen_s1 \
           seeds/gps_frozen_s2 gps_adapt/0 scratch_image/0 frozen_encoder/0 frozen_encoder/1 command_frozen/0 command_frozen/1; do
    "$PY" -m vint_adapt task=evaluate checkpoint="$STUDY/$job/model.pt" $E50 hydra.run.dir="$S3/eval50/${job//\//_}"
done
"$PY" -m vint_adapt task=gps_adapt optim.adapter_lr=1e-3 data.hours=0.02 seed=0 $COMMON50 backbone.checkpoint="$B" hydra.run.dir="$S3/gps_adapt_alr_s0"
for seed in 0 1 2; do
    "$PY" -m vint_adapt task=gps_adapt optim.lr=5e-4 data.hours=0.02 seed=$seed $COMMON50 backbone.checkpoint="$B" hydra.run.dir="$S3/gps_adapt_lr5e-4_s$seed"
done
"$PY" -m vint_adapt task=image_finetune data.hours=0.02 seed=0 $COMMON50 backbone.checkpoint="$B" hydra.run.dir="$S3/image_finetune_s0"
"$PY" -m vint_adapt task=scratch task.goal=routing adapter.name=command data.hours=0.02 seed=0 $COMMON50 hydra.run.dir="$S3/scratch_command_s0"
# equal compute instead of equal steps: the adapter on the frozen backbone (cached features) for 4,000 steps
for seed in 0 1; do
    "$PY" -m vint_adapt task=gps_adapt 'task.freeze=[backbone]' optim.lr=1e-3 data.hours=0.02 seed=$seed \
        ${COMMON50/trainer.max_steps=800/trainer.max_steps=4000} backbone.checkpoint="$B" hydra.run.dir="$S3/gps_frozen_4000steps_s$seed"
done

mkdir -p results
"$PY" -m vint_adapt.results "$STUDY" outputs/study2_short "$S3" --out results/table.csv --plot --notebook

# session 4: a backbone pretrained with colour augmentation (data.colour_jitter=1.0; otherwise the same
# pretraining), then the same adaptation recipes on it (50-episode evaluations in the test town), and the
# two pretrained backbones driven zero-shot with image goals in the test town (30 episodes)
S4="${STUDY4_DIR:-outputs/study4}"
"$PY" -m vint_adapt task=pretrain data.pool_hours=0.2 trainer.max_epochs=6 data.colour_jitter=1.0 logger.wandb=false \
    trainer.enable_progress_bar=false hydra.run.dir="$S4/pretrain_cj"
BJ="$S4/pretrain_cj/model.pt"
for seed in 0 1 2; do
    "$PY" -m vint_adapt task=gps_adapt 'task.freeze=[backbone]' optim.lr=1e-3 data.hours=0.02 seed=$seed $COMMON50 backbone.checkpoint="$BJ" hydra.run.dir="$S4/gps_frozen_cj_s$seed"
    "$PY" -m vint_adapt task=gps_adapt optim.lr=5e-4 data.hours=0.02 seed=$seed $COMMON50 backbone.checkpoint="$BJ" hydra.run.dir="$S4/gps_adapt_cj_lr5e-4_s$seed"
done
"$PY" -m vint_adapt task=command_adapt 'task.freeze=[backbone]' optim.lr=1e-3 data.hours=0.02 seed=0 $COMMON50 backbone.checkpoint="$BJ" hydra.run.dir="$S4/command_frozen_cj_s0"
"$PY" -m vint_adapt task=frozen_encoder data.hours=0.02 seed=0 $COMMON50 backbone.checkpoint="$BJ" hydra.run.dir="$S4/frozen_encoder_cj_s0"
"$PY" -m vint_adapt task=evaluate checkpoint="$BJ" env=test eval.episodes=30 logger.wandb=false hydra.run.dir="$S4/eval/pretrain_cj_image"
"$PY" -m vint_adapt task=evaluate checkpoint="$B" env=test eval.episodes=30 logger.wandb=false hydra.run.dir="$S4/eval/pretrain_plain_image"
# seeds 1 and 2 of the routing and image rows (plain backbone) and of their scratch baselines
for seed in 1 2; do
    "$PY" -m vint_adapt task=command_adapt 'task.freeze=[backbone]' optim.lr=1e-3 data.hours=0.02 seed=$seed $COMMON50 backbone.checkpoint="$B" hydra.run.dir="$S4/seeds/command_frozen_s$seed"
    "$PY" -m vint_adapt task=frozen_encoder data.hours=0.02 seed=$seed $COMMON50 backbone.checkpoint="$B" hydra.run.dir="$S4/seeds/frozen_encoder_s$seed"
    "$PY" -m vint_adapt task=scratch task.goal=routing adapter.name=command data.hours=0.02 seed=$seed $COMMON50 hydra.run.dir="$S4/seeds/scratch_command_s$seed"
    "$PY" -m vint_adapt task=scratch data.hours=0.02 seed=$seed $COMMON50 hydra.run.dir="$S4/seeds/scratch_image_s$seed"
done
"$PY" -m vint_adapt task=image_finetune data.hours=0.02 seed=0 $COMMON50 backbone.checkpoint="$BJ" hydra.run.dir="$S4/image_finetune_cj_s0"
"$PY" -m vint_adapt task=gps_adapt 'task.freeze=[backbone]' optim.lr=1e-3 data.hours=0.02 seed=0 \
    ${COMMON50/trainer.max_steps=800/trainer.max_steps=4000} backbone.checkpoint="$BJ" hydra.run.dir="$S4/gps_frozen_cj_4000steps_s0"
"$PY" -m vint_adapt.results "$STUDY" outputs/study2_short "$S3" "$S4" --out results/table.csv --plot --notebook

# session 5: the GPS adapter on the frozen plain backbone at lr 3e-3 (800 steps) and seed 2 of its 4,000-step
# row; linear probing then fine-tuning (optim.adapter_only_steps) of the whole model; GPS goals with 1 and 4
# target trajectories (data.hours=0.01 / 0.06) for scratch and the frozen-backbone adapter. From this session
# on, optim.warmup_epochs counts the loader's batches (earlier 800-step runs had 0 warmup steps, now ~10).
S5="${STUDY5_DIR:-outputs/study5}"
FROZEN3="task=gps_adapt task.freeze=[backbone] optim.lr=3e-3 backbone.checkpoint=$B"
SCRATCH_GPS="task=scratch task.goal=position adapter.name=gps"
LPFT="task=gps_adapt optim.lr=2e-4 optim.adapter_lr=3e-3 optim.adapter_only_steps=400 data.hours=0.02"
for seed in 0 1 2; do
    "$PY" -m vint_adapt $FROZEN3 data.hours=0.02 seed=$seed $COMMON50 hydra.run.dir="$S5/gps_frozen_lr3e-3_s$seed"
done
"$PY" -m vint_adapt task=gps_adapt 'task.freeze=[backbone]' optim.lr=1e-3 data.hours=0.02 seed=2 \
    ${COMMON50/trainer.max_steps=800/trainer.max_steps=4000} backbone.checkpoint="$B" hydra.run.dir="$S5/gps_frozen_4000steps_s2"
for seed in 0 1; do
    "$PY" -m vint_adapt $LPFT seed=$seed $COMMON50 backbone.checkpoint="$B" hydra.run.dir="$S5/gps_lpft_s$seed"
done
"$PY" -m vint_adapt ${LPFT/data.hours=0.02/data.hours=0.06} seed=0 $COMMON50 backbone.checkpoint="$B" hydra.run.dir="$S5/gps_lpft_4traj_s0"
"$PY" -m vint_adapt $LPFT seed=0 $COMMON50 backbone.checkpoint="$BJ" hydra.run.dir="$S5/gps_lpft_cj_s0"
for seed in 0 1 2; do
    "$PY" -m vint_adapt $SCRATCH_GPS data.hours=0.01 seed=$seed $COMMON50 hydra.run.dir="$S5/scratch_gps_1traj_s$seed"
    "$PY" -m vint_adapt $FROZEN3 data.hours=0.01 seed=$seed $COMMON50 hydra.run.dir="$S5/gps_frozen_lr3e-3_1traj_s$seed"
    "$PY" -m vint_adapt $FROZEN3 data.hours=0.06 seed=$seed $COMMON50 hydra.run.dir="$S5/gps_frozen_lr3e-3_4traj_s$seed"
    "$PY" -m vint_adapt task=command_adapt 'task.freeze=[backbone]' optim.lr=3e-3 data.hours=0.02 seed=$seed $COMMON50 \
        backbone.checkpoint="$B" hydra.run.dir="$S5/command_frozen_lr3e-3_s$seed"
    "$PY" -m vint_adapt task=frozen_encoder optim.lr=5e-4 data.hours=0.02 seed=$seed $COMMON50 backbone.checkpoint="$B" \
        hydra.run.dir="$S5/frozen_encoder_lr5e-4_s$seed"
done
for seed in 0 1; do
    "$PY" -m vint_adapt $SCRATCH_GPS data.hours=0.06 seed=$seed $COMMON50 hydra.run.dir="$S5/scratch_gps_4traj_s$seed"
done
# seeds 3 and 4 at 2 trajectories (scratch: seed 3 only)
for seed in 3 4; do
    "$PY" -m vint_adapt $FROZEN3 data.hours=0.02 seed=$seed $COMMON50 hydra.run.dir="$S5/gps_frozen_lr3e-3_s$seed"
done
"$PY" -m vint_adapt $SCRATCH_GPS data.hours=0.02 seed=3 $COMMON50 hydra.run.dir="$S5/scratch_gps_s3"
"$PY" -m vint_adapt.results "$STUDY" outputs/study2_short "$S3" "$S4" "$S5" --out results/table.csv --plot --notebook

# ---- session 6 (issue 16): where the lane is lost; every setting chosen on the `val` town, `test` evaluated
# once. Each block is an experiment config (conf/experiment/s6_*.yaml) whose sweep names its job folders.
for experiment in s6_scratch_gps s6_scratch_forward s6_scratch_routing_image \
                  s6_val_references s6_val_models s6_val_cruise_goals s6_val_settings s6_test s6_test_references; do
    "$PY" -m vint_adapt -m +experiment=$experiment
done
"$PY" -m vint_adapt.results outputs/s6 --out results/table_session6.csv
