#!/usr/bin/env bash
# Session 35 (issue 18, in-lane): the image recipe of results/session32/val_adapted.sh (image_finetune + shift 0.5
# + 0.3 s return, 4 target trajectories, on the 240-town stage's fp32 model that was exported as vint_source240)
# fine-tuned for 300 steps instead of 800, seeds 0-1, 50 val episodes, against those rows (800 steps; best
# target-val checkpoints at steps 430 and 780). Then the val table of the session (with results/session35/val_probes.sh's
# rows). Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
for seed in 0 1; do
  "$PY" -m vint_adapt -m +experiment=s29_val_image_recovery seed=$seed \
    backbone.checkpoint=outputs/s32/pretrain_shift_towns240/model.pt trainer.max_steps=300 \
    hydra.sweep.dir=outputs/s35/val hydra.sweep.subdir=towns240_image_finetune_act1-4_shift0.5_tau0.3_steps300_h0.06_s$seed \
    task.skip_done=true
done
"$PY" -m vint_adapt.results outputs/s35/val --out results/table_session35_val.csv
