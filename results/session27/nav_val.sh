#!/usr/bin/env bash
# Session 27 (issue 19): an image model over the val town, 10 episodes of >= 300 m, every variant with
# eval.reroute=true (a turn off the episode's route is a detour: the map's plan or the explorer may take another
# way to the goal): a map whose shortcuts the model's distance head links (task=topomap checkpoint=), navigated
# with the head localising (window rule), with the frame's pixels picking the node (window rule, and the belief
# filter at temperature 8), and with the pose (a reference); then exploration with no map of the route and the far
# goal image straight to ViNT (explore_val.sh). MODEL= the image model (default: session 20's image_finetune
# seed 0, re-run in session 27 by +experiment=s20_test_image seed=0).
# Run from the repository root.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
M=${MODEL:-outputs/s20/test/image_finetune_act1-4_h0.06_s0/model.pt}
N=${NAME:-s20img}
MAP=outputs/s27/maps/val_$N
[[ -f $MAP/graph.json ]] || "$PY" -m vint_adapt task=topomap env=val checkpoint=$M logger.wandb=false hydra.run.dir=$MAP
for variant in "model" "pixels graph.localize=pixels" \
               "pixels_belief graph.localize=pixels graph.tracking=belief graph.belief_temperature=8" \
               "oracle graph.localize=oracle"; do
  set -- $variant; name=$1; shift
  [[ -f outputs/s27/nav_val/${N}_$name/summary.json ]] && continue
  "$PY" -m vint_adapt task=navigate env=val topomap=$MAP checkpoint=$M eval.episodes=10 eval.reroute=true \
    logger.wandb=false "$@" hydra.run.dir=outputs/s27/nav_val/${N}_$name
done
MODEL=$M NAME=$N bash results/session27/explore_val.sh
