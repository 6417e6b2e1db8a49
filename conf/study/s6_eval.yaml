# @package _global_
# Session 6 evaluations: task=evaluate of a reference policy (policy=) or a model folder (checkpoint=), with
# 20 episodes in the val town, where every setting is chosen. s6_test evaluates the final models once, in test.
defaults:
  - override /task: evaluate
  - override /env: val
eval:
  episodes: 20
logger:
  wandb: false
