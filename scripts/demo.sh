#!/usr/bin/env bash
# Set up (if needed) and run the main job end to end on the built-in highway-env domain:
# collect target-town driving -> pretrain a backbone on the source towns (cached) -> GPS-goal adaptation
# -> closed-loop evaluation in the held-out test town. Extra arguments are Hydra overrides.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
# the recipe is fixed (chosen on the val town), so the demo evaluates its final model in the held-out test town
exec "$VINT_ADAPT_PY" -m vint_adapt task=gps_adapt eval.env=test "$@"
