#!/usr/bin/env bash
# Session 23 (issue 18, "beats scratch at 1 trajectory" for routing): a whole-model routing recipe at one target
# trajectory, chosen in the val town. command_adapt (every weight trained from the shipped backbone, lr 1e-4
# cosine) against the frozen-encoder recipe the study uses at 4 trajectories (command_frozen_encoder), both on
# 1 target trajectory (data.hours=0.01), 800 steps, seeds 0-1, 20 val episodes each:
# outputs/s23/val/<task>_routing_h0.01_s<seed>, results/table_session23_val.csv.
# Run from the repository root; the session ran it as one stream of one thread beside another job.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
for seed in 0 1; do
  for task in command_frozen_encoder command_adapt; do
    "$PY" -m vint_adapt +study=s8_adapt task=$task data.hours=0.01 seed=$seed task.skip_done=true \
      task.resume=auto hydra.run.dir=outputs/s23/val/${task}_routing_h0.01_s$seed
  done
done
"$PY" -m vint_adapt.results outputs/s23/val --out results/table_session23_val.csv
