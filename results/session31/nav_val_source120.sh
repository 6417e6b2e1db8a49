#!/usr/bin/env bash
# Session 31 (issue 19): the image model adapted from vint_source120 (the val run of results/session31/val_backbone.sh,
# image_finetune + shift 0.5 + 0.3 s return, seed 0; val 0.975 against the vint_source80 model's 0.942) over the
# val town's >= 300 m routes (10 episodes, eval.reroute=true): the official chain along each route, the lane map
# with the pose localising along the plan, and the lane map with the head's belief filter and the goal by its
# pixels, against the same variants of the vint_source80 model (results/session30/nav_lanes_val.sh,
# results/session31/nav_val.sh). Run from the repository root after those (they build the map).
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../navigate_variants.sh"
M=outputs/s31/val/tau3k_image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt
OUT=outputs/s31/nav_val
MAP=outputs/s30/maps/val_lanes_every3
variants=("route graph.mode=route graph.localize=oracle"
          "lanes_oracle_follow topomap=$MAP graph.localize=oracle graph.follow_plan=true"
          "lanes_model_belief_goalpix topomap=$MAP graph.localize=model graph.tracking=belief graph.goal_localize=pixels")
navigate_variants "$OUT" source120 task=navigate graph.node_every=3 env=val checkpoint=$M eval.episodes=10 \
  eval.reroute=true logger.wandb=false -- "${variants[@]}"
