"""Image-goal task (the original ViNT): the goal is a future frame, with official negative mining."""

from __future__ import annotations

from typing import Sequence

import numpy as np
import torch

from vint_adapt.data.sampling import GoalDraw, Sample, SamplingConfig, draw_image_goal
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.data.transforms import frames_to_channels
from vint_adapt.registry import register_task
from vint_adapt.tasks.base import GoalContext, TaskSpec


@register_task("image")
class ImageTask(TaskSpec):
    """Goal = the frame at an offset uniform over ``0..max_goal_dist``; offset 0 is a negative."""

    name = "image"
    default_adapter = "image"
    uses_negatives = True
    cross_drive_goals = True

    def draw_goal(
        self,
        rng: np.random.Generator,
        sample: Sample,
        trajectories: Sequence[Trajectory],
        goals_index: np.ndarray,
        config: SamplingConfig,
    ) -> GoalDraw:
        """Official image-goal draw (see :func:`vint_adapt.data.sampling.draw_image_goal`)."""
        return draw_image_goal(rng, sample, goals_index, config)

    def training_goal(
        self, draw: GoalDraw, trajectories: Sequence[Trajectory], goal_pos: np.ndarray
    ) -> torch.Tensor:
        """The goal frame as uint8 ``[3, H, W]``."""
        return frames_to_channels(trajectories[draw.traj_index].frames[draw.goal_time][None])

    def mirror_goal(self, goal: torch.Tensor) -> torch.Tensor:
        """The goal frame ``[3, H, W]`` flipped left-right, as the context frames are."""
        return torch.flip(goal, dims=[-1])

    def eval_goal(self, ctx: GoalContext) -> torch.Tensor:
        """The frame rendered at the route goal pose, uint8 ``[3, H, W]``."""
        if ctx.goal_frame is None:
            raise ValueError("the image task needs GoalContext.goal_frame (a frame rendered at the goal pose)")
        return frames_to_channels(np.asarray(ctx.goal_frame)[None])
