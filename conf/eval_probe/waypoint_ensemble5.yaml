# @package _global_
# Evaluation probe: the controller tracks the weighted mean of the last 5 predictions for the same instants
# (a prediction j policy steps old weighs 0.7**j; session 34's val choice: in-lane +0.06, success -0.01 over the
# image, routing and GPS val models of vint_source240).
eval:
  waypoint_ensemble: 5
  waypoint_ensemble_decay: 0.7
