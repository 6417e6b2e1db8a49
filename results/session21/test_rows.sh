#!/usr/bin/env bash
# Session 21 (issue 18, targets): scratch in the held-out test town next to session 20's rows on the shipped
# backbone (same target data, steps, seeds 0-2, 50 episodes): routing and image goals with 4 target trajectories
# (results/table_session21.csv).
# Run from the repository root; the session ran it as two streams of one thread each ("a" and "b").
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
stream=${1:-all}
if [[ $stream == a || $stream == all ]]; then
  "$PY" -m vint_adapt -m +experiment=s21_test_scratch
fi
if [[ $stream == b || $stream == all ]]; then
  "$PY" -m vint_adapt -m +experiment=s21_test_scratch_image
fi
if [[ $stream == all ]]; then
  "$PY" -m vint_adapt.results outputs/s21/test --out results/table_session21.csv
fi
