# @package _global_
# Evaluation probe: pure-pursuit look-ahead floor 4 m (default 3).
eval:
  lookahead_min: 4.0
