#!/usr/bin/env bash
# Session 22 (issue 19, and issue 18's image goals), val town: the image recipe (image_finetune on the shipped
# backbone, 4 target trajectories, session 17's goal settings) with half its positive goals taken from another
# drive of the target town that passed the same place (data.cross_drive=0.5), and without (its baseline on the
# same backbone, machine and seeds), each driven on val (20 episodes); then the seed-0 model's distance head
# localising on session 21's val map (outputs/s21/maps/val_s20img, made by results/session21/nav_val.sh) over the
# 6 drives of another val collection (seed 1), beside the same replay with session 20's model (no cross-drive
# goals): results/session22/replay_val_*.json, results/table_session22_val.csv.
# Run from the repository root, after results/session21/nav_val.sh; the session ran seed 1's two runs in parallel.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
IMAGE="+study=s8_adapt task=image_finetune data.hours=0.06 data.max_dist_cat=8 data.max_action_distance=5
  eval.goal_horizon_s=0.75 task.skip_done=true task.resume=auto"
for seed in 0 1; do
  "$PY" -m vint_adapt $IMAGE seed=$seed data.cross_drive=0.5 hydra.run.dir=outputs/s22/val/image_finetune_xdrive0.5_s$seed
  "$PY" -m vint_adapt $IMAGE seed=$seed hydra.run.dir=outputs/s22/val/image_finetune_s$seed
done
drives=$(ls -d .cache/datasets/val_0.1h_seed1_* | head -n 1)
for model in "xdrive0.5 outputs/s22/val/image_finetune_xdrive0.5_s0/model.pt" \
             "s20img outputs/s20/test/image_finetune_act1-4_h0.06_s0/model.pt"; do
  set -- $model
  "$PY" -m vint_adapt.navigation.replay outputs/s21/maps/val_s20img --checkpoint $2 --drives "$drives" --every 8 \
    --variants window belief belief:temperature=4 belief:temperature=8 --out results/session22/replay_val_$1.json
done
"$PY" -m vint_adapt.results outputs/s22/val --out results/table_session22_val.csv
