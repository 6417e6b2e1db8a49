#!/usr/bin/env bash
# Set up (if needed) and run the main job end to end on the built-in highway-env domain:
# collect target-town driving -> GPS-goal adaptation of the pretrained backbone -> closed-loop evaluation in the
# held-out test town. Extra arguments are Hydra overrides.
# The backbone is the shipped one (vint_adapt/weights/vint_source40.pt); for another architecture a small
# pretraining on generated source towns is made first (task.pretrain_recipe=pretrain_small, cached).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
# the recipe is fixed (chosen on the val town), so the demo evaluates its final model in the held-out test town
exec "$VINT_ADAPT_PY" -m vint_adapt task=gps_adapt task.pretrain_recipe=pretrain_small eval.env=test "$@"
