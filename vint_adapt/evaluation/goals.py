"""Goals at evaluation time: the route point the task's lead ahead, handed to the task spec as a :class:`GoalContext`.

One :class:`GoalProvider` serves every task spec through :meth:`TaskSpec.eval_goal`:

* goal point = the route point ``horizon_s`` ahead of the route point closest to the ego (clamped to the route
  end), with the route heading there. "Ahead" is set by ``pace`` (:data:`GOAL_PACES`): ``route`` — the point
  the autopilot reaches ``horizon_s`` seconds later at its speed plan (slower into turns), which is how the
  training goals were drawn (a future frame a window of seconds ahead: ``horizon_s`` defaults to the task's
  ``goal_lead_s``, the centre of that window for positions and commands); ``cruise`` — ``horizon_s * cruise_speed``
  metres of arc length, however much the road bends;
* ``position``: that point in the ego frame, normalised by the task spec;
* ``routing``: the command the task spec derives from it;
* ``image`` (or any spec with ``needs_goal_frame = True``): the egocentric frame rendered at that route pose
  by the env's own camera. It shows the **static map and the ego car** at the goal pose, and no traffic or
  parked cars: the goal is a place, not a moment, and a goal photo taken "in the future" could not know where
  traffic will be. The ego is drawn because the camera's own car is in every frame it takes (the top-down
  view shows it at a fixed spot; the forward camera skips it): every training goal, a recorded future frame,
  shows it, and a goal frame without it is an input the model never saw (results/README.md, session 16).

World / robot frame conventions are those of :mod:`vint_adapt.geometry`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from vint_adapt.geometry import sim_to_world
from vint_adapt.sim.autopilot import route_pace
from vint_adapt.data.transforms import normalize_frames
from vint_adapt.evaluation.settings import GOAL_PACES
from vint_adapt.tasks.base import GoalContext, TaskSpec


def needs_goal_frame(spec: TaskSpec) -> bool:
    """Whether ``spec.eval_goal`` needs a rendered goal frame (image goals, or specs that say so)."""
    flag = getattr(spec, "needs_goal_frame", None)
    if flag is not None:
        return bool(flag)
    from vint_adapt.tasks.image import ImageTask

    return isinstance(spec, ImageTask)


def render_goal_frame(env: Any, position_sim: np.ndarray, heading_sim: float) -> np.ndarray:
    """The frame the env's camera would take with the ego at ``position_sim`` / ``heading_sim`` (highway-env
    frame) and no other vehicle or parked car anywhere: an image goal (module docstring)."""
    from vint_adapt.sim.env import EgoVehicle  # its size, so a view needs no episode started

    pose = (np.asarray(position_sim), float(heading_sim))
    return env.camera.render(*pose, [(*pose, EgoVehicle.LENGTH, EgoVehicle.WIDTH, "ego")])


def route_goal_pose(env: Any, s: float) -> tuple[np.ndarray, float, np.ndarray, float]:
    """Goal pose at route arc length ``s`` (clamped to the route): (world xy, world yaw, sim xy, sim heading)."""
    route = env.route
    position_sim, heading_sim = route.pose_at(min(float(s), float(route.length)))
    position_world, yaw_world = sim_to_world(position_sim, heading_sim)
    return position_world, float(yaw_world), np.asarray(position_sim), float(heading_sim)


class GoalProvider:
    """Makes the batched goal input of a task spec for the current state of a :class:`TownEnv`.

    ``provider(env) -> goal`` (batch of 1, ready for the model: image goals ImageNet-normalised float
    ``[1, 3, H, W]``, positions float ``[1, 2]``, commands int64 ``[1]``). :attr:`last_context` keeps the
    :class:`GoalContext` of the last call (for pictures and tests).
    """

    def __init__(self, spec: TaskSpec, normalizer: float, cruise_speed: float,
                 horizon_s: float | None = None, pace: str = "route") -> None:
        if pace not in GOAL_PACES:
            raise ValueError(f"eval.goal_pace must be one of {GOAL_PACES}, got '{pace}'")
        self.spec = spec
        self.normalizer = float(normalizer)
        horizon_s = spec.goal_lead_s if horizon_s is None else horizon_s  # None: the task's own lead
        self.horizon_s, self.pace = float(horizon_s), pace
        self.horizon_m = float(horizon_s) * float(cruise_speed)
        self.render_frame = needs_goal_frame(spec)
        self.last_context: GoalContext | None = None
        self._pace_of: tuple[Any, np.ndarray] | None = None  # (route, route_pace of it)

    def goal_arc_length(self, env: Any) -> float:
        """Route arc length of the goal now (module docstring: ``horizon_s`` ahead at the chosen pace)."""
        if self.pace == "cruise":
            return float(env.progress) + self.horizon_m
        route = env.route
        if self._pace_of is None or self._pace_of[0] is not route or len(self._pace_of[1]) != len(route.s):
            self._pace_of = (route, route_pace(route, env.config.cruise_speed, env.config.max_lateral_accel))
        times = self._pace_of[1]
        now = float(np.interp(env.progress, route.s, times))
        return float(np.interp(now + self.horizon_s, times, route.s))

    def context(self, env: Any) -> GoalContext:
        """The :class:`GoalContext` for ``env`` now (renders the goal frame when the spec needs one)."""
        ego_position, ego_yaw = env.ego_pose()
        goal_position, goal_yaw, goal_sim, heading_sim = route_goal_pose(env, self.goal_arc_length(env))
        frame = render_goal_frame(env, goal_sim, heading_sim) if self.render_frame else None
        return GoalContext(ego_position=np.asarray(ego_position, dtype=np.float64), ego_yaw=float(ego_yaw),
                           goal_position=goal_position, goal_yaw=goal_yaw, normalizer=self.normalizer,
                           goal_frame=frame)

    def __call__(self, env: Any) -> Any:
        ctx = self.context(env)
        try:
            goal = self.spec.eval_goal(ctx)
        except ValueError:
            if self.render_frame:
                raise
            # a spec that needs a frame but does not say so: render from now on
            self.render_frame = True
            ctx = self.context(env)
            goal = self.spec.eval_goal(ctx)
        self.last_context = ctx
        return batch_goal(goal)


def prepare_goal(goal: Any) -> Any:
    """Same rule as :func:`vint_adapt.training.module.prepare_goal` (uint8 image goals are ImageNet-normalised,
    everything else passes through), without importing Lightning into evaluation."""
    if isinstance(goal, torch.Tensor) and goal.dtype == torch.uint8:
        return normalize_frames(goal)
    return goal


def batch_goal(goal: Any) -> Any:
    """Add the batch dimension to an unbatched task-spec goal and normalise uint8 image goals."""
    if isinstance(goal, torch.Tensor):
        return prepare_goal(goal.unsqueeze(0))
    if isinstance(goal, np.ndarray):
        return prepare_goal(torch.from_numpy(goal).unsqueeze(0))
    if isinstance(goal, dict):
        return {k: batch_goal(v) for k, v in goal.items()}
    if isinstance(goal, (tuple, list)):
        return type(goal)(batch_goal(v) for v in goal)
    return goal
