# @package _global_
# A final model meets the held-out test town once: 50 closed-loop episodes there, on the same episodes (routes,
# traffic) for every row. Every setting was chosen on val before (study/s8_adapt evaluates there).
eval:
  env: test
  episodes: 50
