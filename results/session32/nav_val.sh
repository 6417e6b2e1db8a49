#!/usr/bin/env bash
# Session 32 (issue 19): session 31's best pose-free lane-map variant (belief tracking + the goal's node by its
# pixels: 0.302 on val, results/session31/nav_val.sh) with graph.follow_plan=true, which now also moves the
# belief along the plan (graph.belief_plan_share 0.9, and 0.6, at a plan node with several ways on), on the same 10 val
# episodes, map and image model (MODEL=, default: the val run of +experiment=s29_val_image_recovery, seed 0).
# Run from the repository root after results/session30/nav_lanes_val.sh (it builds the map).
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../navigate_variants.sh"
M=${MODEL:-outputs/s29/val/image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt}
N=${NAME:-s29tau}
OUT=outputs/s32/nav_val
MAP=outputs/s30/maps/val_lanes_every3
variants=("lanes_model_belief_follow_goalpix graph.localize=model graph.tracking=belief graph.follow_plan=true graph.goal_localize=pixels"
          "lanes_model_belief_follow0.6_goalpix graph.localize=model graph.tracking=belief graph.follow_plan=true graph.belief_plan_share=0.6 graph.goal_localize=pixels")
navigate_variants "$OUT" "$N" task=navigate topomap=$MAP graph.node_every=3 env=val checkpoint=$M eval.episodes=10 \
  eval.reroute=true logger.wandb=false -- "${variants[@]}"
