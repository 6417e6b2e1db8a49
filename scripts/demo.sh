#!/usr/bin/env bash
# Set up (if needed) and run the main job end to end on the built-in highway-env domain:
# collect target-town driving -> GPS-goal adaptation of the shipped backbone (task=gps_frozen_encoder, the GPS
# recipe chosen on the val town: frozen encoder, decoder + adapter trained on cached features) -> closed-loop
# evaluation of 10 episodes in the held-out test town. Extra arguments are Hydra overrides.
# The backbone is the shipped one (vint_adapt/weights/vint_source240.pt); for another architecture a small
# pretraining on generated source towns is made first (task.pretrain_recipe=pretrain_small, cached).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
# the recipe is fixed (chosen on the val town), so the demo evaluates its final model in the held-out test town
exec "$VINT_ADAPT_PY" -m vint_adapt task=gps_frozen_encoder task.pretrain_recipe=pretrain_small eval.env=test \
  eval.episodes=10 trainer.enable_progress_bar=false "$@"
