#!/usr/bin/env bash
# Session 32 (issue 18, shipping): the adapted val rows on the 240-town candidate (+experiment=
# s32_pretrain_shift_towns240, outputs/s32/pretrain_shift_towns240; val zero-shot 0.857 against the shipped 0.606),
# seed 0, 4 target trajectories, 50 val episodes, the recipes and episodes of session 31's rows on vint_source120
# (results/session31/val_backbone.sh): images (image_finetune + shift 0.5 + 0.3 s return; 0.975), routing
# (command_adapt + shift 0.5; 0.901) and GPS (gps_frozen_encoder; 0.985). Stream "a" runs the image row, "b" GPS
# then routing (one core each); no argument runs all.
# Run from the repository root after the pretraining.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
NEW=outputs/s32/pretrain_shift_towns240/model.pt
stream=${1:-all}
if [[ $stream != b ]]; then
  "$PY" -m vint_adapt -m +experiment=s29_val_image_recovery seed=0 backbone.checkpoint=$NEW \
    hydra.sweep.dir=outputs/s32/val hydra.sweep.subdir=towns240_image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0 \
    task.skip_done=true
fi
if [[ $stream != a ]]; then
  "$PY" -m vint_adapt +study=s8_adapt seed=0 task=gps_frozen_encoder eval.episodes=50 backbone.checkpoint=$NEW \
    hydra.run.dir=outputs/s32/val/towns240_gps_frozen_encoder_h0.06_s0 task.skip_done=true
  "$PY" -m vint_adapt -m +experiment=s28_val_routing_shift data.lateral_shift=0.5 backbone.checkpoint=$NEW \
    hydra.sweep.dir=outputs/s32/val hydra.sweep.subdir=towns240_command_adapt_shift0.5_h0.06_s0 task.skip_done=true
fi
