#!/usr/bin/env bash
# Session 31 (issue 18, item 4): session 30's continued pretraining (+experiment=s30_pretrain_shift_tau,
# outputs/s30/pretrain_shift_tau/model.pt) exported as the shipped backbone vint_adapt/weights/vint_source120.pt
# (fp16, its record beside it), chosen on val against vint_source80 (results/session31/val_backbone.sh). Run from
# the repository root after that pretraining.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
"$PY" -m vint_adapt.backbones export outputs/s30/pretrain_shift_tau/model.pt --name vint_source120 \
  --command "python -m vint_adapt -m +experiment=s29_pretrain_shift backbone.checkpoint=<vint_source80.pt, git show e824cf2:vint_adapt/weights/vint_source80.pt> && python -m vint_adapt -m +experiment=s30_pretrain_shift_tau" \
  --info steps=18000 \
  'stages=[{"recipe":"vint_source80 (pretrain + pretrain_bright)","steps":12000,"towns":"generated:0-39 + bright:0-39","session":"14, 20"},{"recipe":"pretrain_shift","experiment":"s29_pretrain_shift","steps":3000,"peak_lr":0.0001,"towns":"generated:0-39 + bright:0-39 + tinted:0-39","hours":15,"lateral_shift":0.5,"lateral_shift_recovery_s":0.5,"session":29,"train_seconds":1672},{"recipe":"pretrain_shift","experiment":"s30_pretrain_shift_tau","steps":3000,"peak_lr":0.0001,"towns":"generated:0-39 + bright:0-39 + tinted:0-39","hours":15,"lateral_shift":0.5,"lateral_shift_recovery_s":0.3,"session":30,"train_seconds":1940}]' \
  'source=120 generated towns x 0.125 h (generated:0-39, bright:0-39, tinted:0-39), 15 h' colour_jitter=0 \
  'sessions=14, 20 (vint_source80), 29, 30 (the two shifted stages), 31 (exported)' \
  'validation={"step":18000,"stage_step":3000,"source_val_towns":"generated:0-39 + bright:0-39 + tinted:0-39","total_loss":0.0823,"distance_loss":10.42,"distance_mae_frames":2.29,"distance_spearman":0.839,"distance_negative_auc":0.928,"action_loss":0.0603}' \
  'val_town_session31={"zero_shot_image_success":0.606,"zero_shot_image_in_lane":0.463,"images_finetune_shift_tau_4traj_seeds01":0.963,"routing_command_adapt_shift_4traj_seed0":0.901,"gps_gfe_4traj_seed0":0.985}'
