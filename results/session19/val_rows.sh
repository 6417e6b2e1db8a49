#!/usr/bin/env bash
# Session 19 (issues 18, 20): the val-town rows of the look-robust candidate (outputs/s19/pretrain_bright) against
# the shipped backbone, and GNM's routing and image rows (seed 0, 4 target trajectories, 20 episodes). Run from
# the repository root after the s19_pretrain_bright experiment and s18_pretrain_gnm.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
NEW=outputs/s19/pretrain_bright/model.pt
SHIP=vint_adapt/weights/vint_source40.pt
"$PY" -m vint_adapt.evaluation.offset_probe $SHIP $NEW --town val --points 40 --labels shipped bright3k \
  --out outputs/s19/probe_val_bright.json
"$PY" -m vint_adapt.evaluation.offset_probe $SHIP $NEW --town generated:0 --points 40 --labels shipped bright3k \
  --out outputs/s19/probe_generated0.json
for t in bright:0 bright:3; do
  "$PY" -m vint_adapt.evaluation.offset_probe $NEW --town $t --points 40 --out outputs/s19/probe_${t/:/}.json
done
for t in bright:0 bright:3 bright:5; do
  "$PY" -m vint_adapt.evaluation.offset_probe $NEW --town val --look-from $t --points 40 \
    --out outputs/s19/probe_val_look_${t/:/}.json
done
for model in shipped:$SHIP bright3k:$NEW; do
  "$PY" -m vint_adapt task=evaluate checkpoint=${model#*:} env=val eval.episodes=20 logger.wandb=false \
    hydra.run.dir=outputs/s19/val/zero_shot_${model%%:*}
done
for task in command_frozen_encoder gps_frozen_encoder; do
  "$PY" -m vint_adapt +study=s8_adapt seed=0 task=$task data.hours=0.06 backbone.checkpoint=$NEW \
    hydra.run.dir=outputs/s19/val/bright3k_${task}_h0.06_s0
done
IMAGE="task=image_finetune data.max_dist_cat=8 data.max_action_distance=5 eval.goal_horizon_s=0.75"
"$PY" -m vint_adapt +study=s8_adapt seed=0 data.hours=0.06 $IMAGE backbone.checkpoint=$NEW \
  hydra.run.dir=outputs/s19/val/bright3k_image_finetune_act1-4_h0.06_s0
GNM="backbone.arch=gnm backbone.obs_encoding_size=1024 backbone.checkpoint=outputs/s18/pretrain_gnm/model.pt task.family=GNM"
"$PY" -m vint_adapt +study=s8_adapt seed=0 task=command_frozen_encoder data.hours=0.06 $GNM \
  hydra.run.dir=outputs/s19/val/gnm_cfe_h0.06_s0
"$PY" -m vint_adapt +study=s8_adapt seed=0 data.hours=0.06 $IMAGE $GNM \
  hydra.run.dir=outputs/s19/val/gnm_image_finetune_act1-4_h0.06_s0
TINTED=outputs/s19/pretrain_tinted/model.pt  # the second stage (s19_pretrain_tinted)
"$PY" -m vint_adapt.evaluation.offset_probe $TINTED --town val --points 40 --labels tinted3k \
  --out outputs/s19/probe_val_tinted.json
"$PY" -m vint_adapt task=evaluate checkpoint=$TINTED env=val eval.episodes=20 logger.wandb=false \
  hydra.run.dir=outputs/s19/val/zero_shot_tinted3k
for task in command_frozen_encoder gps_frozen_encoder; do
  "$PY" -m vint_adapt +study=s8_adapt seed=0 task=$task data.hours=0.06 backbone.checkpoint=$TINTED \
    hydra.run.dir=outputs/s19/val/tinted3k_${task}_h0.06_s0
done
"$PY" -m vint_adapt.results outputs/s19/val outputs/s18/val/gnm_gfe_h0.06_s0 --out results/table_session19_val.csv
