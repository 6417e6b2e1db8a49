#!/usr/bin/env bash
# Session 33 (issue 19): navigation in the held-out test town, once, 20 episodes of >= 300 m (eval.reroute=true),
# with seed 0 of vint_source240's image test rows (+experiment=s33_test_source240_image, a final model of a recipe
# chosen on val): the official single-path chain along each episode's route localised by the distance head's
# belief filter (graph.tracking=belief: on val 1.000, 10 of 10 arrived, localised within 2 nodes 0.92,
# results/session33/nav_val_source240.sh), against the same chain by the official window rule (val 0.504), the
# chain localised by the pose (the privileged reference, val 1.000), the far goal image with no map (val 0.183) and
# the lane map of the town with the head's belief and the goal by its pixels (val 0.158), on the same episodes.
# Run from the repository root after results/session30/nav_test.sh (it builds the test town's lane map).
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
source "$(dirname "${BASH_SOURCE[0]}")/../navigate_variants.sh"
M=outputs/s33/test/source240_image_finetune_image_act1-4_shift0.5_tau0.3_h0.06_s0/model.pt
MAP=outputs/s30/maps/test_lanes_every3
navigate_variants outputs/s33/nav_test source240 task=navigate graph.node_every=3 env=test checkpoint=$M \
  eval.episodes=20 eval.reroute=true logger.wandb=false -- \
  "route_model_belief graph.mode=route graph.localize=model graph.tracking=belief" \
  "route_model graph.mode=route graph.localize=model" \
  "route graph.mode=route graph.localize=oracle" "direct graph.mode=direct" \
  "lanes_model_belief_goalpix topomap=$MAP graph.localize=model graph.tracking=belief graph.goal_localize=pixels"
