# @package _global_
# Closed-loop evaluation: python -m vint_adapt task=evaluate checkpoint=<run dir or model.pt> env=test
# or a sanity policy: policy=oracle | policy=straight | policy=autopilot (the data collector, no perturbations)
task:
  name: evaluate
  kind: evaluate
