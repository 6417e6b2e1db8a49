#!/usr/bin/env bash
# Session 24 (issue 20): the paper's SimCLR row. task=simclr on the source towns' frames (+experiment=s24_simclr,
# 600 steps), then ViNT's architecture with that EfficientNet trained on the 4 target trajectories like scratch
# and evaluated once in the held-out test town, 50 episodes, seeds 0-2 (session 24 ran seed 0; session 27 all three
# on the encoder trained again by the same command): image goals, routing commands, GPS positions
# (+experiment=s24_test_simclr_image, s24_test_simclr; results/table_session24.csv).
# Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
"$PY" -m vint_adapt -m +experiment=s24_simclr task.resume=auto
"$PY" -m vint_adapt -m +experiment=s24_test_simclr_image task.skip_done=true task.resume=auto
"$PY" -m vint_adapt -m +experiment=s24_test_simclr task.skip_done=true task.resume=auto
"$PY" -m vint_adapt.results outputs/s24/test --out results/table_session24.csv
