#!/usr/bin/env bash
# Session 28 (issues 18 and 19): data.lateral_shift for the image-goal recipe on val, 4 target trajectories, 50
# episodes: without / with it at seeds 0-1 (+experiment=s28_val_image_shift), then at seed 0 the shift on every
# item (p = 1) and up to 2 m (p = 0.5), and the offset probe of the seed-0 pair (results/session28/
# offset_probe_val.json); results/table_session28_val.csv. Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
"$PY" -m vint_adapt -m +experiment=s28_val_image_shift task.skip_done=true
"$PY" -m vint_adapt -m +experiment=s28_val_image_shift data.lateral_shift=1.0 seed=0 task.skip_done=true
"$PY" -m vint_adapt -m +experiment=s28_val_image_shift data.lateral_shift_max_m=2.0 data.lateral_shift=0.5 seed=0 \
  hydra.sweep.subdir='${task.name}_act1-4_shift${data.lateral_shift}_max${data.lateral_shift_max_m}_h${data.hours}_s${seed}' \
  task.skip_done=true
V=outputs/s28/val
"$PY" -m vint_adapt.evaluation.offset_probe $V/image_finetune_act1-4_shift0.0_h0.06_s0/model.pt \
  $V/image_finetune_act1-4_shift0.5_h0.06_s0/model.pt --town val --points 40 --labels base shift0.5 \
  --out results/session28/offset_probe_val.json
"$PY" -m vint_adapt.results $V --out results/table_session28_val.csv
