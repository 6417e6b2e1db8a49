# @package _global_
# Collect autopilot driving in env=<town>: python -m vint_adapt task=collect env=target data.hours=0.5
task:
  name: collect
  kind: collect
data:
  hours: null
