#!/usr/bin/env bash
# Session 30 (issue 19): a map of the val town driven once along every lane (task=topomap graph.source=lanes, a
# node every 3 frames, 6 m, as the official chain spaces them), navigated on the >= 300 m routes of
# results/session28/nav_val.sh (10 episodes, eval.reroute=true) with the car localised by its pose (a reference),
# by the frame's pixels, and by the distance head, each with and without graph.follow_plan. MODEL= the image model (default: the val run of
# +experiment=s29_val_image_recovery, shift 0.5, return 0.3 s, seed 0); its chain, map-of-drives and direct rows
# come from `MODEL=<it> NAME=s29tau bash results/session28/nav_val.sh`. Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../navigate_variants.sh"
M=${MODEL:-outputs/s29/val/image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt}
N=${NAME:-s29tau}
OUT=outputs/s30/nav_val
MAP=outputs/s30/maps/val_lanes_every3
[[ -f $MAP/graph.json ]] || "$PY" -m vint_adapt task=topomap env=val graph.source=lanes graph.node_every=3 \
  checkpoint=$M logger.wandb=false hydra.run.dir=$MAP
# the same with graph.follow_plan=true: localised among the next nodes of the plan while on it (the map's window
# let the branches beside a junction's entry, a few metres apart, pull the car off its plan)
variants=("lanes_oracle graph.localize=oracle" "lanes_pixels graph.localize=pixels" "lanes_model graph.localize=model")
for v in "${variants[@]}"; do variants+=("${v%% *}_follow ${v#* } graph.follow_plan=true"); done
navigate_variants "$OUT" "$N" task=navigate topomap=$MAP graph.node_every=3 env=val checkpoint=$M eval.episodes=10 \
  eval.reroute=true logger.wandb=false -- "${variants[@]}"
