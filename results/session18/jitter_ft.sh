#!/usr/bin/env bash
# session 18: does colour jitter give the shipped backbone lane perception in the held-out look? 1000 more
# pretraining steps on the same source towns, jitter 0.5, then the offset probe in val (exploratory)
set -u
cd "$(dirname "$0")/../.."
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 SDL_VIDEODRIVER=offscreen WANDB_MODE=offline
.venv/bin/python -m vint_adapt task=pretrain task.init=pretrained data.colour_jitter=${1:-0.5} trainer.max_steps=1000 \
  optim.lr=1e-4 trainer.val_check_interval=500 logger.wandb=false trainer.enable_progress_bar=false task.resume=auto \
  hydra.run.dir=outputs/s18/jitter_ft_cj${1:-0.5}
