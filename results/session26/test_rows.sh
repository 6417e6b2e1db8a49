#!/usr/bin/env bash
# Session 26 (issue 18, item 6): the image-goal point at 2 target trajectories in the held-out test town, seeds
# 0-2 (session 26 ran seed 0, session 27 all three):
# scratch next to the shipped backbone's image recipe chosen on val at 4 (+experiment=s26_test_2traj_image);
# results/table_session26.csv. Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
"$PY" -m vint_adapt -m +experiment=s26_test_2traj_image task.skip_done=true task.resume=auto
"$PY" -m vint_adapt.results outputs/s26/test --out results/table_session26.csv
