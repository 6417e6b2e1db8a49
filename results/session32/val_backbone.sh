#!/usr/bin/env bash
# Session 32 (issue 18, zero-shot): the third shifted pretraining stage (+experiment=s32_pretrain_shift3,
# outputs/s32/pretrain_shift3), the mean of its weights with the second stage's (outputs/s30/pretrain_shift_tau,
# exported as the shipped vint_source120; outputs/s32/avg_stage23) and the second stage trained on 240 towns
# instead (+experiment=s32_pretrain_shift_towns240) driven zero-shot with image goals on the val
# town (50 episodes, the default 1.5 s goal lead), against vint_source120 on the same episodes (0.606,
# outputs/s30/val/zero_shot_shift_tau3k, results/session30/val_backbone.sh). Run from the repository root after
# the pretrainings.
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
export SDL_VIDEODRIVER=offscreen
if [[ ! -f outputs/s32/avg_stage23/model.pt ]]; then
  "$PY" - <<'PY'
from vint_adapt.checkpoint import load_checkpoint, save_checkpoint

second, third = (load_checkpoint(p) for p in ("outputs/s30/pretrain_shift_tau/model.pt",
                                              "outputs/s32/pretrain_shift3/model.pt"))
mean = {k: ((v.float() + third["state_dict"][k].float()) / 2).to(v.dtype) if v.is_floating_point() else v
        for k, v in second["state_dict"].items()}
save_checkpoint("outputs/s32/avg_stage23/model.pt", mean,
                **{k: v for k, v in third.items() if k not in ("format", "state_dict")})
PY
fi
for name in pretrain_shift3 avg_stage23 pretrain_shift_towns240; do
  out=outputs/s32/val/zero_shot_$name
  [[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate checkpoint=outputs/s32/$name/model.pt \
    env=val eval.episodes=50 logger.wandb=false hydra.run.dir=$out
done
# then, as the 240-town stage passed the shipped backbone on val (0.857 against 0.606), once in the held-out test
# town (its own table, results/table_session32_zero_shot.csv: the backbone is not shipped yet, so it stays out of
# results/shipped)
out=outputs/s32/test_zero_shot/zero_shot_pretrain_shift_towns240
[[ -f $out/summary.json ]] || "$PY" -m vint_adapt task=evaluate checkpoint=outputs/s32/pretrain_shift_towns240/model.pt \
  env=test eval.episodes=50 logger.wandb=false hydra.run.dir=$out
"$PY" -m vint_adapt.results outputs/s32/test_zero_shot --out results/table_session32_zero_shot.csv
