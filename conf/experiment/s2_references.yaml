# @package _global_
# Session 2: the oracle waypoints and driving straight on the test town's routes, 10 episodes
# (outputs/study2/<policy>).
defaults:
  - override /task: evaluate
  - override /env: test
eval:
  episodes: 10
logger:
  wandb: false
hydra:
  sweep:
    dir: outputs/study2
    subdir: ${policy}
  sweeper:
    params:
      policy: oracle,straight
