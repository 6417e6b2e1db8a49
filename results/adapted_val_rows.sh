# Sourced by the backbone-comparison results scripts (sessions 31-32): session 31's three adapted val rows on a
# candidate backbone (4 target trajectories, 50 val episodes, the shipped backbone's recipes), each skipped by the
# job itself once done (task.skip_done=true), so a re-run finishes what a stopped one left.
#   val_image_row <backbone model.pt> <sweep dir> <tag> <seed>   image_finetune + shift 0.5 + 0.3 s return
#   val_routing_row <backbone model.pt> <sweep dir> <tag> [seed] command_adapt + shift 0.5, seed 0 by default
#   val_gps_row <backbone model.pt> <sweep dir> <tag>            gps_frozen_encoder, seed 0
# Each writes <sweep dir>/<tag>_<the row's recipe>_h0.06_s<seed>.
val_image_row() {
  "$PY" -m vint_adapt -m +experiment=s29_val_image_recovery seed=$4 backbone.checkpoint=$1 \
    hydra.sweep.dir=$2 hydra.sweep.subdir=$3_image_finetune_act1-4_shift0.5_tau0.3_h0.06_s$4 task.skip_done=true
}
val_routing_row() {
  local seed=${4:-0}
  "$PY" -m vint_adapt -m +experiment=s28_val_routing_shift data.lateral_shift=0.5 backbone.checkpoint=$1 \
    seed=$seed hydra.sweep.dir=$2 hydra.sweep.subdir=$3_command_adapt_shift0.5_h0.06_s$seed task.skip_done=true
}
val_gps_row() {
  "$PY" -m vint_adapt +study=s8_adapt seed=0 task=gps_frozen_encoder eval.episodes=50 backbone.checkpoint=$1 \
    hydra.run.dir=$2/$3_gps_frozen_encoder_h0.06_s0 task.skip_done=true
}
