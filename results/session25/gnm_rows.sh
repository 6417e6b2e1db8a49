#!/usr/bin/env bash
# Session 25 (issue 20; run in session 26, and again in session 27 with image seeds 0-2 on a GNM pretrained
# again by the same command): GNM's routing and image rows (seeds 0-2 each) in the held-out test town. GNM pretrained by the shipped backbone's first recipe (+experiment=s18_pretrain_gnm, 9,000 steps on
# generated:0-39; ~80 min on both cores), then ViNT's routing and image recipes on it (+experiment=s25_test_gnm,
# s25_test_gnm_image; results/table_session25_gnm.csv). Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
"$PY" -m vint_adapt -m +experiment=s18_pretrain_gnm task.resume=auto
"$PY" -m vint_adapt -m +experiment=s25_test_gnm_image task.skip_done=true task.resume=auto
"$PY" -m vint_adapt -m +experiment=s25_test_gnm task.skip_done=true task.resume=auto
"$PY" -m vint_adapt.results outputs/s25/test_gnm --out results/table_session25_gnm.csv
