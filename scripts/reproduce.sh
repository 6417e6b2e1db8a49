#!/usr/bin/env bash
# The reproduction study at the scale a 2-core CPU carries in about two hours (results/README.md has the
# figures, hardware and wall times). Every training job evaluates itself in closed loop in the held-out
# `test` town (eval.env=test, 10 episodes from the fixed seeds 1000..1009).
#   1. pretrain a ViNT from scratch on the three source towns (0.2 h each, 6 epochs, ~2,050 steps);
#   2. adapt / fine-tune it on target-town data (0.02 h and 0.06 h requested; whole 60 s trajectories out of a
#      0.1 h pool, so 0.031 h and 0.060 h used), and train the same architecture from scratch on the same data.
#      Every method gets the same optimisation budget: 800 AdamW steps of batch 16;
#   3. a short-budget contrast: 8 epochs (145 steps) of whole-model fine-tuning;
#   4. collect everything into results/table.csv and run the analysis notebook.
# The session ran step 2 as two parallel streams of one thread each; the jobs are the same.
# Larger studies: raise data.pool_hours, the data.hours lists and trainer.max_steps; add seed=0,1,2.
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
"$PY" -m vint_adapt -m task=scratch task.goal=position adapter.name=gps seed=1,2 data.hours=0.02 $COMMON hydra.sweep.dir="$STUDY/seeds_scratch_gps"
"$PY" -m vint_adapt -m task=gps_adapt 'task.freeze=[backbone]' optim.lr=1e-3 seed=1,2 data.hours=0.02 $COMMON backbone.checkpoint="$B" hydra.sweep.dir="$STUDY/seeds_gps_frozen"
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

# ---- session 6 (issue 16): where the lane is lost; settings chosen on the `val` town, `test` evaluated once.
# Scratch GPS on 4 target trajectories (0.06 h), 800 steps, 3 seeds; the forward-camera variant and the
# junction-recovery data variant on seed 0; every choice (goal pace, controller look-ahead, goal horizon,
# speed from waypoints, camera) on val with 20 episodes; the final models on test with 50.
S6="${STUDY6_DIR:-outputs/s6}"
TRAIN6="task=scratch task.goal=position adapter.name=gps data.hours=0.06 env=target data.pool_hours=0.1 trainer.max_epochs=1000 trainer.max_steps=800 trainer.check_val_every_n_epoch=10 logger.wandb=false trainer.enable_progress_bar=false task.evaluate_after=false"
for seed in 0 1 2; do
    "$PY" -m vint_adapt $TRAIN6 seed=$seed hydra.run.dir="$S6/scratch_gps_4traj_s$seed"
done
"$PY" -m vint_adapt $TRAIN6 seed=0 data.camera=forward hydra.run.dir="$S6/scratch_gps_4traj_fwd_s0"
"$PY" -m vint_adapt task=evaluate policy=oracle env=val eval.episodes=20 logger.wandb=false hydra.run.dir="$S6/eval_val/oracle"
"$PY" -m vint_adapt task=evaluate policy=autopilot env=val eval.episodes=20 logger.wandb=false hydra.run.dir="$S6/eval_val/autopilot"
V6="env=val eval.episodes=20 logger.wandb=false"
"$PY" -m vint_adapt task=evaluate checkpoint="$S6/scratch_gps_4traj_s0" $V6 eval.goal_pace=cruise hydra.run.dir="$S6/eval_val/scratch_topdown_cruise"
"$PY" -m vint_adapt task=evaluate checkpoint="$S6/scratch_gps_4traj_s0" $V6 hydra.run.dir="$S6/eval_val/scratch_topdown_route"
# the settings probed on val (kept out of the committed table: each is the seed-0 model under another setting)
P6="${S6}_probes"
"$PY" -m vint_adapt task=evaluate checkpoint="$S6/scratch_gps_4traj_s0" $V6 eval.speed_from_waypoints=true hydra.run.dir="$P6/eval_val/scratch_topdown_route_wpspeed"
for o in eval.lookahead_min=2.0 eval.lookahead_min=4.0 eval.goal_horizon_s=1.25 eval.goal_horizon_s=1.75; do
    "$PY" -m vint_adapt task=evaluate checkpoint="$S6/scratch_gps_4traj_s0" $V6 eval.pictures=false $o hydra.run.dir="$P6/eval_val/probe_${o//[=.]/_}"
done
"$PY" -m vint_adapt task=evaluate checkpoint="$S6/scratch_gps_4traj_fwd_s0" $V6 hydra.run.dir="$S6/eval_val/scratch_forward_route"
for seed in 1 2; do
    "$PY" -m vint_adapt task=evaluate checkpoint="$S6/scratch_gps_4traj_s$seed" $V6 hydra.run.dir="$S6/eval_val/scratch_topdown_route_s$seed"
done
# routing commands and image goals from scratch (seed 0), same data and budget
TRAIN6_ANY="${TRAIN6/task.goal=position adapter.name=gps /}"
"$PY" -m vint_adapt $TRAIN6_ANY task.goal=routing adapter.name=command seed=0 hydra.run.dir="$S6/scratch_routing_4traj_s0"
"$PY" -m vint_adapt $TRAIN6_ANY seed=0 hydra.run.dir="$S6/scratch_image_4traj_s0"
for job in scratch_routing_4traj_s0 scratch_image_4traj_s0; do
    "$PY" -m vint_adapt task=evaluate checkpoint="$S6/$job" $V6 hydra.run.dir="$S6/eval_val/$job"
done
# the final models, once each, in the held-out test town
for job in scratch_gps_4traj_s0 scratch_gps_4traj_s1 scratch_gps_4traj_s2 scratch_routing_4traj_s0 scratch_image_4traj_s0; do
    "$PY" -m vint_adapt task=evaluate checkpoint="$S6/$job" env=test eval.episodes=50 logger.wandb=false hydra.run.dir="$S6/eval_test/$job"
done
for policy in oracle autopilot straight; do
    "$PY" -m vint_adapt task=evaluate policy=$policy env=test eval.episodes=50 logger.wandb=false hydra.run.dir="$S6/eval_test/$policy"
done
"$PY" -m vint_adapt.results "$S6" --out results/table_session6.csv
