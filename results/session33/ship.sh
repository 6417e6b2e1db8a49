#!/usr/bin/env bash
# Session 33 (issue 18, item 4): session 32's shifted stage on 240 towns (+experiment=s32_pretrain_shift_towns240,
# outputs/s32/pretrain_shift_towns240/model.pt) exported as the shipped backbone vint_adapt/weights/vint_source240.pt
# (fp16, its record beside it), chosen on val against vint_source120 (results/session32/val_backbone.sh and
# val_adapted.sh; the test rows of +experiment=s33_test_source240_* are reported, not chosen on). Run from the
# repository root after that pretraining.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
"$PY" -m vint_adapt.backbones export outputs/s32/pretrain_shift_towns240/model.pt --name vint_source240 \
  --command "python -m vint_adapt -m +experiment=s29_pretrain_shift backbone.checkpoint=<vint_source80.pt, git show e824cf2:vint_adapt/weights/vint_source80.pt> && python -m vint_adapt -m +experiment=s30_pretrain_shift_tau && python -m vint_adapt -m +experiment=s32_pretrain_shift_towns240" \
  --info steps=21000 \
  'stages=[{"recipe":"vint_source80 (pretrain + pretrain_bright)","steps":12000,"towns":"generated:0-39 + bright:0-39","session":"14, 20"},{"recipe":"pretrain_shift","experiment":"s29_pretrain_shift","steps":3000,"peak_lr":0.0001,"towns":"generated:0-39 + bright:0-39 + tinted:0-39","hours":15,"lateral_shift":0.5,"lateral_shift_recovery_s":0.5,"session":29,"train_seconds":1672},{"recipe":"pretrain_shift","experiment":"s30_pretrain_shift_tau","steps":3000,"peak_lr":0.0001,"towns":"generated:0-39 + bright:0-39 + tinted:0-39","hours":15,"lateral_shift":0.5,"lateral_shift_recovery_s":0.3,"session":30,"train_seconds":1940},{"recipe":"pretrain_shift","experiment":"s32_pretrain_shift_towns240","steps":3000,"peak_lr":0.0001,"towns":"generated:0-79 + bright:0-79 + tinted:0-79","hours":30,"lateral_shift":0.5,"lateral_shift_recovery_s":0.3,"session":32,"train_seconds":3062}]' \
  'source=240 generated towns x 0.125 h (generated:0-79, bright:0-79, tinted:0-79), 30 h' colour_jitter=0 \
  'sessions=14, 20 (vint_source80), 29, 30 (vint_source120), 32 (the 240-town stage), 33 (exported)' \
  'validation={"step":21000,"stage_step":3000,"source_val_towns":"generated:0-79 + bright:0-79 + tinted:0-79","total_loss":0.1294,"distance_loss":11.13,"distance_mae_frames":2.21,"distance_spearman":0.830,"distance_negative_auc":0.911,"action_loss":0.1475}' \
  'val_town_session32={"zero_shot_image_success":0.857,"zero_shot_image_in_lane":0.436,"images_finetune_shift_tau_4traj_seed0":0.953,"routing_command_adapt_shift_4traj_seed0":0.964,"gps_gfe_4traj_seed0":0.984}'
