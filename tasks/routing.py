"""Routing-command task: left / right / straight from the lateral coordinate of a position goal."""

from __future__ import annotations

from typing import Sequence

import numpy as np
import torch

from vint_adapt.data.sampling import GoalDraw
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.registry import register_task
from vint_adapt.tasks.base import GoalContext
from vint_adapt.tasks.position import PositionTask

LEFT = 0
RIGHT = 1
STRAIGHT = 2
COMMAND_NAMES = ("left", "right", "straight")  # indexed by the constants above
NUM_COMMANDS = len(COMMAND_NAMES)
LATERAL_THRESHOLD = 0.05  # on the normalised lateral coordinate (paper)


def command_from_lateral(y: float, threshold: float = LATERAL_THRESHOLD) -> int:
    """Command index of a normalised ego-frame lateral coordinate (y left): left, right or straight."""
    if y > threshold:
        return LEFT
    if y < -threshold:
        return RIGHT
    return STRAIGHT


@register_task("routing")
class RoutingTask(PositionTask):
    """Goal = command index (int64 scalar) of the position goal 1.25-1.75 s ahead."""

    name = "routing"
    default_adapter = "command"
    uses_negatives = False

    def __init__(
        self, min_horizon_s: float = 1.25, max_horizon_s: float = 1.75, threshold: float = LATERAL_THRESHOLD
    ) -> None:
        super().__init__(min_horizon_s, max_horizon_s)
        self.threshold = float(threshold)

    def options(self) -> dict:
        """The position task's options and the command ``threshold`` (routing has no lead of its own)."""
        options = {key: value for key, value in super().options().items() if key != "lead_s"}
        return {**options, "threshold": self.threshold}

    def training_goal(
        self, draw: GoalDraw, trajectories: Sequence[Trajectory], goal_pos: np.ndarray
    ) -> torch.Tensor:
        """Command index of the drawn future position, int64 scalar."""
        return torch.tensor(command_from_lateral(float(goal_pos[1]), self.threshold), dtype=torch.int64)

    def mirror_goal(self, goal: torch.Tensor) -> torch.Tensor:
        """The mirrored command: left and right swapped, straight kept."""
        swapped = {LEFT: RIGHT, RIGHT: LEFT}.get(int(goal), int(goal))
        return torch.tensor(swapped, dtype=torch.int64)

    def eval_goal(self, ctx: GoalContext) -> torch.Tensor:
        """Command index of the route goal point, int64 scalar."""
        pos = super().eval_goal(ctx)
        return torch.tensor(command_from_lateral(float(pos[1]), self.threshold), dtype=torch.int64)
