#!/usr/bin/env bash
# Session 33 (issue 19): the image model adapted from the 240-town candidate, now the shipped vint_source240 (the
# val run of results/session32/val_adapted.sh, image_finetune + shift 0.5 + 0.3 s return, seed 0; val 0.953), over
# the val town's >= 300 m routes (10 episodes, eval.reroute=true), the variants of
# results/session31/nav_val_source120.sh on the same episodes: the official chain along each route, the lane map
# with the pose localising along the plan, and the lane map with the head's belief filter and the goal by its
# pixels; and, as the model drives the oracle-localised chain to every goal, the chain localised by the distance
# head (the official deployment's rule: the best of the nodes around the last one), by the pixels, and by the
# head's belief filter (also localising every 4th step only, for speed), and the far goal image with no map.
# Run from the repository root after results/session30/nav_lanes_val.sh (it builds the map).
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../navigate_variants.sh"
M=outputs/s32/val/towns240_image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt
OUT=outputs/s33/nav_val
MAP=outputs/s30/maps/val_lanes_every3
variants=("route graph.mode=route graph.localize=oracle"
          "lanes_oracle_follow topomap=$MAP graph.localize=oracle graph.follow_plan=true"
          "lanes_model_belief_goalpix topomap=$MAP graph.localize=model graph.tracking=belief graph.goal_localize=pixels"
          "route_model graph.mode=route graph.localize=model" "direct graph.mode=direct"
          "route_pixels graph.mode=route graph.localize=pixels"
          "route_model_belief graph.mode=route graph.localize=model graph.tracking=belief"
          "route_model_belief_every4 graph.mode=route graph.localize=model graph.tracking=belief graph.localize_every=4")
navigate_variants "$OUT" source240 task=navigate graph.node_every=3 env=val checkpoint=$M eval.episodes=10 \
  eval.reroute=true logger.wandb=false -- "${variants[@]}"
