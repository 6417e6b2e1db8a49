# @package _global_
# Evaluation probe: goals 1.5 s ahead at cruise speed (the sessions 1-5 definition).
eval:
  goal_pace: cruise
