#!/usr/bin/env bash
# Session 22 (issue 18, targets): the 1-target-trajectory points in the held-out test town, the recipe on the
# shipped backbone against scratch (same data, steps, seeds 0-2, 50 episodes each): routing
# (+experiment=s22_test_1traj) and image goals (+experiment=s22_test_1traj_image). Seed by seed, recipe then
# scratch, so a stopped stream leaves matched pairs (results/table_session22.csv).
# Run from the repository root; the session ran it as two streams of one thread each ("a" routing, "b" images).
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
stream=${1:-all}
for seed in 0 1 2; do
  if [[ $stream == a || $stream == all ]]; then
    for task in command_frozen_encoder scratch; do
      "$PY" -m vint_adapt -m +experiment=s22_test_1traj task=$task seed=$seed task.skip_done=true
    done
  fi
  if [[ $stream == b || $stream == all ]]; then
    for task in image_finetune scratch; do
      "$PY" -m vint_adapt -m +experiment=s22_test_1traj_image task=$task seed=$seed task.skip_done=true
    done
  fi
done
if [[ $stream == all ]]; then
  "$PY" -m vint_adapt.results outputs/s22/test --out results/table_session22.csv
fi
