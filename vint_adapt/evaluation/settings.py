"""The closed-loop evaluation settings: the ``eval`` config node, declared once.

:class:`EvalConfig` is both the Hydra schema of ``eval.*`` (registered through :mod:`vint_adapt.config`) and the
object the runner takes; it inherits the waypoint controller's gains (:class:`ControllerConfig`), so
``eval.lookahead_min`` and friends are set like any other evaluation key and reach the controller whole.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, Optional

from vint_adapt.evaluation.controller import ControllerConfig


class GoalPace(StrEnum):
    """What "ahead" means for the goal (``eval.goal_pace``)."""

    route = "route"  # at the autopilot's speed plan, slower into turns (how training goals were drawn)
    cruise = "cruise"  # at cruise speed, however much the road bends


GOAL_PACES = tuple(GoalPace)


@dataclass
class EvalConfig(ControllerConfig):
    """Closed-loop evaluation: which episodes, how they end, where the goal sits, what is drawn."""

    episodes: int = 5
    seed: int = 1000  # episode i uses seed + i (route, start, traffic): models are compared on the same episodes
    max_steps: int = 240  # policy steps (4 Hz) before a time-out
    route_length: float = 150.0  # [m] routes are the first lanes of a random route reaching this length
    pictures: bool = True  # rollout.png, frames.png / frames.gif in the eval directory
    # the town of the evaluation after training (null = the training env); task=evaluate uses env=. The
    # validation town by default: settings are chosen there, and a final model meets `test` once, on purpose
    # (task=evaluate env=test, or eval.env=test)
    env: Optional[str] = "val"
    traffic: bool = True
    stop_on_failure: bool = True  # end an episode when it leaves the road (collisions always end it)
    # a turn off the route re-plans it from the lane the car took (a detour, not a failure: vint_adapt/sim/env.py);
    # for policies that choose their own way to the goal (task=explore)
    reroute: bool = False
    # goal = the route point this many seconds ahead, at eval.goal_pace; null = the goal task's own lead
    # (TaskSpec.goal_lead_s: a position goal's is its training window's centre, 0.75 s; the others' 1.5 s)
    goal_horizon_s: Optional[float] = None
    goal_pace: GoalPace = GoalPace.route
    oracle_horizon: int = 5  # waypoints given by policy=oracle / straight (a model: its len_traj_pred)
    strip_frames: int = 16  # frames in frames.png / frames.gif (first episode)

    @classmethod
    def from_node(cls, node: Any) -> "EvalConfig":
        """An ``eval`` config node (or a plain mapping, or None) as an :class:`EvalConfig`, missing keys at
        their defaults and types checked by OmegaConf."""
        from omegaconf import OmegaConf

        if isinstance(node, cls):
            return node
        merged = OmegaConf.merge(OmegaConf.structured(cls), node if node is not None else {})
        return OmegaConf.to_object(merged)

    def to_dict(self) -> dict[str, Any]:
        """The settings as a JSON-friendly dict (stored in each evaluation summary)."""
        return dataclasses.asdict(self)
