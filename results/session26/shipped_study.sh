#!/usr/bin/env bash
# Sessions 24-35 (issue 18, item 6): the study on the shipped backbone in one table, its paper-style summary, curves
# and the executed notebook (results/shipped/), from the committed tables of the sessions that ran its test-town
# rows (their job folders are not kept): scratch GPS (16), GNM GPS (19), the shipped backbone's rows at 4 target
# trajectories and zero-shot (20), scratch at 4 (21), both at 1 (22, 23), SimCLR (24), the 2- and 16-trajectory
# points (25), GNM's routing and image rows (25, run in 26), the 2-trajectory image point (26), and from session
# 27 the GNM (19, 25) and SimCLR (24) tables regenerated with seeds 0-2 and the ViNT-FE and LoRA image rows (27),
# session 28's rows trained with data.lateral_shift (images and routing, the shipped backbone and scratch), and
# session 29's image rows with the shift's quicker return (data.lateral_shift_recovery_s=0.3), and session 30's
# 1-trajectory image rows with the shift and the quicker return, and session 31's rows on the backbone shipped then
# (vint_source120: images, routing and GPS at 4 target trajectories; the earlier rows are on vint_source80, and the
# table tags each pretrained row with its backbone), and session 32's 1-trajectory routing rows with the shift
# (vint_source120 and scratch), and session 33's rows on the backbone shipped since (vint_source240: images,
# routing and GPS at 4 target trajectories, routing at 1, zero-shot), and session 35's points on it at 1 / 2 / 16
# target trajectories (images, GPS, routing), scratch GPS at 1 and the ViNT-FE and LoRA image rows on it (the
# rows finished by then; a later session's run of the same experiments completes them).
# Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
mkdir -p results/shipped
"$PY" -m vint_adapt.results results/table_session16.csv results/table_session19.csv results/table_session20.csv \
  results/table_session21.csv results/table_session22.csv results/table_session23.csv results/table_session24.csv \
  results/table_session25.csv results/table_session25_gnm.csv results/table_session26.csv \
  results/table_session27.csv results/table_session28.csv results/table_session29.csv results/table_session30.csv \
  results/table_session31.csv results/table_session32.csv results/table_session33.csv \
  results/table_session35.csv --out results/shipped/table.csv \
  --plot --notebook
