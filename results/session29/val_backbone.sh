#!/usr/bin/env bash
# Session 29 (issue 18, zero-shot): the continued pretraining with the lateral shift (+experiment=s29_pretrain_shift,
# outputs/s29/pretrain_shift) against the shipped backbone on the val town: the offset probe, zero-shot image goals
# (50 episodes), and adapted from it the session-28 image and routing recipes with the shift (seed 0, 4 target
# trajectories, 50 episodes; the shipped backbone's rows are session 28's, outputs/s28/val). Run from the
# repository root after the pretraining.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
NEW=outputs/s29/pretrain_shift/model.pt
SHIP=vint_adapt/weights/vint_source80.pt
"$PY" -m vint_adapt.evaluation.offset_probe $SHIP $NEW --town val --points 40 --labels shipped shift3k \
  --out results/session29/offset_probe_val_backbone.json
for model in vint_source80:$SHIP shift3k:$NEW; do
  [[ -f outputs/s29/val/zero_shot_${model%%:*}/summary.json ]] && continue  # already evaluated
  "$PY" -m vint_adapt task=evaluate checkpoint=${model#*:} env=val eval.episodes=50 logger.wandb=false \
    hydra.run.dir=outputs/s29/val/zero_shot_${model%%:*}
done
"$PY" -m vint_adapt -m +experiment=s28_val_image_shift data.lateral_shift=0.5 seed=0 backbone.checkpoint=$NEW \
  hydra.sweep.dir=outputs/s29/val hydra.sweep.subdir=shift3k_image_finetune_act1-4_shift0.5_h0.06_s0 task.skip_done=true
"$PY" -m vint_adapt -m +experiment=s28_val_routing_shift data.lateral_shift=0.5 backbone.checkpoint=$NEW \
  hydra.sweep.dir=outputs/s29/val hydra.sweep.subdir=shift3k_command_adapt_shift0.5_h0.06_s0 task.skip_done=true
# the image row's second seed, and GPS (the frozen-encoder recipe) at seed 0
"$PY" -m vint_adapt -m +experiment=s28_val_image_shift data.lateral_shift=0.5 seed=1 backbone.checkpoint=$NEW \
  hydra.sweep.dir=outputs/s29/val hydra.sweep.subdir=shift3k_image_finetune_act1-4_shift0.5_h0.06_s1 task.skip_done=true
for b in shipped:$SHIP shift3k:$NEW; do
  "$PY" -m vint_adapt +study=s8_adapt seed=0 task=gps_frozen_encoder eval.episodes=50 backbone.checkpoint=${b#*:} \
    hydra.run.dir=outputs/s29/val/${b%%:*}_gps_frozen_encoder_h0.06_s0 task.skip_done=true
done
