# @package _global_
# Sessions 3-5 adaptation settings: /study/s2_train with 50 closed-loop episodes after training.
defaults:
  - s2_train
eval:
  episodes: 50
