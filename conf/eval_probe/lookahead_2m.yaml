# @package _global_
# Evaluation probe: pure-pursuit look-ahead floor 2 m (default 3).
eval:
  lookahead_min: 2.0
