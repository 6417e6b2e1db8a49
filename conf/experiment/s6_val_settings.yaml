# @package _global_
# Session 6: the evaluation settings probed on val with the seed-0 model, one at a time (conf/eval_probe/), into
# outputs/s6_probes/eval_val/<probe>. None beat the defaults (results/README.md, session 6).
defaults:
  - /study/s6_eval
checkpoint: outputs/s6/scratch_gps_4traj_s0
eval:
  pictures: false
hydra:
  sweep:
    dir: outputs/s6_probes/eval_val
    subdir: ${hydra:runtime.choices.eval_probe}
  sweeper:
    params:
      +eval_probe: waypoint_speed,lookahead_2m,lookahead_4m,horizon_1_25s,horizon_1_75s
