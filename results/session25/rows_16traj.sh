#!/usr/bin/env bash
# Session 25 (issue 18, item 6): the 16-trajectory points in the held-out test town, scratch next to the shipped
# backbone's recipes, image goals then routing (+experiment=s25_test_16traj_image, s25_test_16traj_routing;
# results/table_session25.csv). Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
"$PY" -m vint_adapt -m +experiment=s25_test_16traj_image task.skip_done=true task.resume=auto
"$PY" -m vint_adapt -m +experiment=s25_test_16traj_routing task.skip_done=true task.resume=auto
"$PY" -m vint_adapt.results outputs/s25/test --out results/table_session25.csv
