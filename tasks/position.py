"""Position (GPS) task: the goal is a future pose 0.5-1.0 s ahead, in the ego frame, normalised."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import torch

from vint_adapt.data.labels import goal_in_ego_frame
from vint_adapt.data.sampling import GoalDraw, Sample, SamplingConfig, draw_window_goal
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.registry import register_task
from vint_adapt.tasks.base import GoalContext, TaskSpec


def _round_half_up(x: float) -> int:
    return int(math.floor(x + 0.5))


@register_task("position")
class PositionTask(TaskSpec):
    """Goal = ego-frame ``(x, y)`` of the pose ``min_horizon_s..max_horizon_s`` ahead, float32 ``[2]``.

    Normalised like the waypoints (divided by ``metric_waypoint_spacing * waypoint_spacing``); no negatives.
    Evaluation puts the goal ``lead_s`` ahead on the route, by default the window's centre. The window,
    0.5-1.0 s, and so the 0.75 s lead, were chosen on the val town (results/README.md, sessions 15-16): a
    policy steers at its goal point and cuts each turn by about the sagitta of the chord to it. Val in-lane at
    1 / 4 target trajectories (gps_frozen_encoder, seed 0): 0.65 / 0.56 with the 1.25-1.75 s window of sessions
    2-14, 0.92 / 0.87 with session 15's 0.75-1.25 s, 0.93 / 0.97 with 0.5-1.0 s (0.25-0.75 s: 0.86 / 0.97).
    """

    name = "position"
    default_adapter = "gps"
    uses_negatives = False

    def __init__(self, min_horizon_s: float = 0.5, max_horizon_s: float = 1.0,
                 lead_s: float | None = None) -> None:
        if not 0 < min_horizon_s <= max_horizon_s:
            raise ValueError(f"need 0 < min_horizon_s <= max_horizon_s, got {min_horizon_s}, {max_horizon_s}")
        if lead_s is not None and not lead_s > 0:
            raise ValueError(f"need lead_s > 0, got {lead_s}")
        self.min_horizon_s = float(min_horizon_s)
        self.max_horizon_s = float(max_horizon_s)
        self.lead_s = float(lead_s) if lead_s is not None else (self.min_horizon_s + self.max_horizon_s) / 2

    def options(self) -> dict:
        """``min_horizon_s``, ``max_horizon_s`` and ``lead_s``, resolved (see :meth:`TaskSpec.options`)."""
        return {"min_horizon_s": self.min_horizon_s, "max_horizon_s": self.max_horizon_s, "lead_s": self.lead_s}

    @property
    def goal_lead_s(self) -> float:
        """Where evaluation puts the goal: ``lead_s`` seconds ahead (the training goals' typical lead)."""
        return self.lead_s

    def window_frames(self, fps: float) -> tuple[int, int]:
        """Goal-offset window in frames at ``fps``: ``(round(min_s * fps), round(max_s * fps))``, >= 1."""
        lo = max(1, _round_half_up(self.min_horizon_s * fps))
        return lo, max(lo, _round_half_up(self.max_horizon_s * fps))

    def draw_goal(
        self,
        rng: np.random.Generator,
        sample: Sample,
        trajectories: Sequence[Trajectory],
        goals_index: np.ndarray,
        config: SamplingConfig,
    ) -> GoalDraw:
        """A positive goal uniform in the time window, clipped to the trajectory end."""
        traj = trajectories[sample.traj_index]
        lo, hi = self.window_frames(traj.fps)
        return draw_window_goal(rng, sample, len(traj), lo, hi, config)

    def training_goal(
        self, draw: GoalDraw, trajectories: Sequence[Trajectory], goal_pos: np.ndarray
    ) -> torch.Tensor:
        """The normalised ego-frame goal position, float32 ``[2]``."""
        return torch.as_tensor(np.asarray(goal_pos), dtype=torch.float32)

    def eval_goal(self, ctx: GoalContext) -> torch.Tensor:
        """The route goal point in the ego frame, normalised as in training, float32 ``[2]``."""
        pos = goal_in_ego_frame(ctx.ego_position, ctx.ego_yaw, ctx.goal_position, ctx.normalizer)
        return torch.as_tensor(pos, dtype=torch.float32)

    def mirror_goal(self, goal: torch.Tensor) -> torch.Tensor:
        """The mirrored goal position: its lateral coordinate (y, left) negated."""
        return goal * torch.tensor([1.0, -1.0], dtype=goal.dtype)
