#!/usr/bin/env bash
# Session 25 (issue 18, item 6): the 16- and 2-target-trajectory points in the held-out test town, seed 0: image
# goals and routing at 16 trajectories, scratch next to the shipped backbone's recipes chosen on val at 4
# (+experiment=s25_test_16traj_image, s25_test_16traj_routing), and the frozen-encoder routing and GPS recipes at 2
# (+experiment=s25_test_2traj); results/table_session25.csv. Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
"$PY" -m vint_adapt -m +experiment=s25_test_16traj_image task.skip_done=true task.resume=auto
"$PY" -m vint_adapt -m +experiment=s25_test_16traj_routing task.skip_done=true task.resume=auto
"$PY" -m vint_adapt -m +experiment=s25_test_2traj task.skip_done=true task.resume=auto
"$PY" -m vint_adapt.results outputs/s25/test --out results/table_session25.csv
