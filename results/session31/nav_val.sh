#!/usr/bin/env bash
# Session 31 (issue 19): the val lane map of results/session30/nav_lanes_val.sh (outputs/s30/maps/val_lanes_every3,
# a node every 3 frames) navigated with the belief filter (graph.tracking=belief) instead of the window rule, and
# with the goal image's node found by its pixels (graph.goal_localize=pixels: the head found it in 3 of 10 val
# episodes, the pixels in 9), on the same 10 episodes (>= 300 m, eval.reroute=true) and the same image model
# (MODEL=, default: the val run of +experiment=s29_val_image_recovery, seed 0). Run from the repository root
# after results/session30/nav_lanes_val.sh (it builds the map).
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../navigate_variants.sh"
M=${MODEL:-outputs/s29/val/image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt}
N=${NAME:-s29tau}
OUT=outputs/s31/nav_val
MAP=outputs/s30/maps/val_lanes_every3
variants=("lanes_model_belief graph.localize=model graph.tracking=belief"
          "lanes_pixels_belief graph.localize=pixels graph.tracking=belief"
          "lanes_model_goalpix graph.localize=model graph.goal_localize=pixels"
          "lanes_model_belief_goalpix graph.localize=model graph.tracking=belief graph.goal_localize=pixels"
          "lanes_model_follow_goalpix graph.localize=model graph.follow_plan=true graph.goal_localize=pixels")
navigate_variants "$OUT" "$N" task=navigate topomap=$MAP graph.node_every=3 env=val checkpoint=$M eval.episodes=10 \
  eval.reroute=true logger.wandb=false -- "${variants[@]}"
