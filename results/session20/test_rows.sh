#!/usr/bin/env bash
# Session 20 (issue 18, item 6): the backbone shipped in session 20 (vint_source80) in the held-out test town,
# once: zero-shot with image goals (50 episodes; the replaced vint_source40 on the same episodes), and the
# recipes chosen on val adapted from it with 4 target trajectories, seeds 0-2, 50 episodes each (routing and
# GPS: +experiment=s20_test; images: s20_test_image).
# Run from the repository root; the session ran it as two streams of one thread each ("a" and "b").
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
stream=${1:-all}
if [[ $stream == a || $stream == all ]]; then
  "$PY" -m vint_adapt.evaluation.offset_probe vint_adapt/weights/vint_source80.pt --town val --points 40 \
    --labels vint_source80 --out outputs/s20/probe_val_vint_source80.json
  "$PY" -m vint_adapt task=evaluate checkpoint=vint_adapt/weights/vint_source80.pt env=test eval.episodes=50 \
    logger.wandb=false hydra.run.dir=outputs/s20/test/zero_shot_vint_source80
  # the backbone it replaced, on the same episodes (from git history)
  mkdir -p outputs/s20 && git show 95c4123:vint_adapt/weights/vint_source40.pt > outputs/s20/vint_source40.pt
  "$PY" -m vint_adapt task=evaluate checkpoint=outputs/s20/vint_source40.pt env=test eval.episodes=50 \
    logger.wandb=false hydra.run.dir=outputs/s20/test/zero_shot_vint_source40
  "$PY" -m vint_adapt -m +experiment=s20_test
fi
if [[ $stream == b || $stream == all ]]; then
  "$PY" -m vint_adapt -m +experiment=s20_test_image
fi
if [[ $stream == all ]]; then
  "$PY" -m vint_adapt.results outputs/s20/test --out results/table_session20.csv
fi
