# @package _global_
# Evaluation probe: drive at the speed the waypoints' spacing says.
eval:
  speed_from_waypoints: true
