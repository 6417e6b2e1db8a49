# @package _global_
# Session 6: the oracle waypoints, the data's driver and driving straight on the same 50 test episodes
# (outputs/s6/eval_test/<policy>).
defaults:
  - override /task: evaluate
  - override /env: test
eval:
  episodes: 50
logger:
  wandb: false
hydra:
  sweep:
    dir: outputs/s6/eval_test
    subdir: ${policy}
  sweeper:
    params:
      policy: oracle,autopilot,straight
