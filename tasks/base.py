"""The task-spec interface: how a goal is labelled in training and supplied in closed-loop evaluation."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar, Sequence

import numpy as np
import torch

from vint_adapt.data.sampling import GoalDraw, Sample, SamplingConfig
from vint_adapt.data.trajectory import Trajectory


@dataclass(frozen=True)
class GoalContext:
    """What the closed-loop runner knows when it asks a task spec for the goal input.

    Positions and yaws are in the world frame of :mod:`vint_adapt.geometry`.
    """

    ego_position: np.ndarray  # float [2], current pose
    ego_yaw: float
    goal_position: np.ndarray  # float [2], the route point the task's goal lead ahead
    goal_yaw: float
    normalizer: float  # metric_waypoint_spacing * waypoint_spacing, as for the training labels
    goal_frame: np.ndarray | None = None  # uint8 [H, W, 3] rendered at the route goal pose, if any


DEFAULT_GOAL_LEAD_S = 1.5  # [s] how far ahead closed-loop evaluation puts a goal unless its task says otherwise


class TaskSpec(ABC):
    """A goal modality: which goals training draws, what goal input they become, and the eval goal.

    ``training_goal`` and ``eval_goal`` return the same type (unbatched); the caller adds the batch dim.
    """

    name: ClassVar[str] = ""
    default_adapter: ClassVar[str] = ""
    uses_negatives: ClassVar[bool] = False
    # whether a goal drawn on another drive that passed the same place means the same goal (data.cross_drive)
    cross_drive_goals: ClassVar[bool] = False

    def options(self) -> dict:
        """The keyword arguments that rebuild this spec (saved in model files, so a model is evaluated with the
        task it trained with even after a default changes)."""
        return {}

    @property
    def goal_lead_s(self) -> float:
        """Seconds ahead on the route where closed-loop evaluation puts the goal (``eval.goal_horizon_s=null``)."""
        return DEFAULT_GOAL_LEAD_S

    @property
    def can_mirror(self) -> bool:
        """Whether the task mirrors its goals left-right (it has its own :meth:`mirror_goal`): ``data.mirror`` needs it."""
        return type(self).mirror_goal is not TaskSpec.mirror_goal

    def mirror_goal(self, goal: torch.Tensor) -> torch.Tensor:
        """The goal of the left-right mirrored sample (``data.mirror``); a task that cannot mirror says so."""
        raise ValueError(cannot_mirror_message(self))

    @abstractmethod
    def draw_goal(
        self,
        rng: np.random.Generator,
        sample: Sample,
        trajectories: Sequence[Trajectory],
        goals_index: np.ndarray,
        config: SamplingConfig,
    ) -> GoalDraw:
        """Draw the training goal for ``sample`` with the per-sample generator ``rng``."""

    @abstractmethod
    def training_goal(
        self, draw: GoalDraw, trajectories: Sequence[Trajectory], goal_pos: np.ndarray
    ) -> torch.Tensor:
        """The goal input for a drawn goal; ``goal_pos`` is its normalised ego-frame position label."""

    @abstractmethod
    def eval_goal(self, ctx: GoalContext) -> torch.Tensor:
        """The goal input during closed-loop evaluation, of the same type as :meth:`training_goal`."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, default_adapter={self.default_adapter!r})"


def cannot_mirror_message(task: TaskSpec) -> str:
    """The error for ``data.mirror`` with a task that cannot mirror its goals, naming the task."""
    return (f"the '{task.name}' goal cannot be mirrored left-right: set data.mirror=0, or give "
            f"{type(task).__name__} a mirror_goal method")
