# @package _global_
# Session 6: the oracle waypoints and the data's driver on val (outputs/s6/eval_val/<policy>).
defaults:
  - /study/s6_eval
hydra:
  sweep:
    dir: outputs/s6/eval_val
    subdir: ${policy}
  sweeper:
    params:
      policy: oracle,autopilot
