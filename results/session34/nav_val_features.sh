#!/usr/bin/env bash
# Session 34 (issue 19): localising by the policy's own frame tokens (graph.localize=features: each node's
# observation token computed once, the current frame's from the policy step, their gap in frames), on the val
# town's >= 300 m routes with the model and episodes of results/session33/nav_val_source240.sh (10 episodes,
# eval.reroute=true): the official chain along each route inside the belief filter and with the window rule, and
# the lane map inside the belief filter with the goal by its pixels. Why: the head's belief filter arrives 10 of
# 10 there but costs 81 ms a step (three policy steps); the tokens cost a matrix-vector product. Then, for speed,
# the head's belief filter on the chain scoring 8 and 4 candidates a step (graph.belief_candidates; 16 in
# session 33) and localising every 2nd step (session 33: every 4th lost 4 of 10).
# Run from the repository root after results/session30/nav_lanes_val.sh (it builds the lane map).
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../navigate_variants.sh"
M=outputs/s32/val/towns240_image_finetune_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt
OUT=outputs/s34/nav_val
MAP=outputs/s30/maps/val_lanes_every3
variants=("route_features_belief graph.mode=route graph.localize=features graph.tracking=belief"
          "route_features graph.mode=route graph.localize=features"
          "lanes_features_belief_goalpix topomap=$MAP graph.localize=features graph.tracking=belief graph.goal_localize=pixels"
          "route_model_belief_c8 graph.mode=route graph.localize=model graph.tracking=belief graph.belief_candidates=8"
          "route_model_belief_c4 graph.mode=route graph.localize=model graph.tracking=belief graph.belief_candidates=4"
          "route_model_belief_every2 graph.mode=route graph.localize=model graph.tracking=belief graph.localize_every=2")
navigate_variants "$OUT" source240 task=navigate graph.node_every=3 env=val checkpoint=$M eval.episodes=10 \
  eval.reroute=true logger.wandb=false -- "${variants[@]}"
