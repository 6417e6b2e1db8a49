#!/usr/bin/env bash
cd "$(dirname "$0")/../.."
export SDL_VIDEODRIVER=offscreen OMP_NUM_THREADS=1
M=""
for s in 0 1 2; do M="$M outputs/s16/test_gps/gps_frozen_encoder_h0.06_s$s"; done
for s in 0 1 2; do M="$M outputs/s16/test_gps/scratch_mirror_h0.06_s$s"; done
for s in 0 1 2; do M="$M outputs/s17/test/command_frozen_encoder_h0.06_s$s"; done
for s in 0 1 2; do M="$M outputs/s17/test/image_finetune_act1-4_h0.06_s$s@0.75"; done
M="$M vint_adapt/weights/vint_source40.pt outputs/s18/val/cfe_heading_h0.06_s0"
L="gps_fe_s0 gps_fe_s1 gps_fe_s2 scratch_gps_s0 scratch_gps_s1 scratch_gps_s2 routing_cfe_s0 routing_cfe_s1 routing_cfe_s2 image_ft_s0 image_ft_s1 image_ft_s2 zero_shot routing_cfe_heading_val"
for town in val test; do  # session 18: offset and heading sweeps
  .venv/bin/python -m vint_adapt.evaluation.offset_probe $M --town $town --points 40 \
    --out outputs/s18/offset_probe_$town.json --picture outputs/s18/offset_probe_$town.png --labels $L
done
