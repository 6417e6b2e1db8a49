#!/usr/bin/env bash
# Session 30 (issue 19): navigation in the held-out test town, once, 20 episodes of >= 300 m (eval.reroute=true):
# the lane map of the test town (task=topomap graph.source=lanes graph.node_every=3) localised by the distance head
# (the best localiser on val that reads no pose, results/session30/nav_lanes_val.sh) and, as the privileged
# reference, by the pose along the plan (graph.follow_plan=true), against the official single-path chain along
# each episode's own route (pose localising) and the far goal image with no map, on the same episodes. MODEL= the image model (default:
# seed 0 of the session-29 test rows, +experiment=s29_test_image_tau, a final model chosen on val), NAME= its tag,
# OUT= the folder of the runs (session 31: MODEL=<seed 0 of +experiment=s31_test_source120_image> NAME=source120
# OUT=outputs/s31/nav_test). Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../navigate_variants.sh"
M=${MODEL:-outputs/s29/test/image_finetune_image_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt}
N=${NAME:-s29tau}
OUT=${OUT:-outputs/s30/nav_test}
MAP=outputs/s30/maps/test_lanes_every3
[[ -f $MAP/graph.json ]] || "$PY" -m vint_adapt task=topomap env=test graph.source=lanes graph.node_every=3 \
  checkpoint=$M logger.wandb=false hydra.run.dir=$MAP
navigate_variants "$OUT" "$N" task=navigate graph.node_every=3 env=test checkpoint=$M eval.episodes=20 \
  eval.reroute=true logger.wandb=false -- \
  "lanes_model topomap=$MAP graph.localize=model" \
  "lanes_oracle_follow topomap=$MAP graph.localize=oracle graph.follow_plan=true" \
  "route graph.mode=route graph.localize=oracle" "direct graph.mode=direct"
