"""Routing-command task: left / right / straight, from a future pose of the drive.

Two labelling rules (``rule``), the same in training (the drawn future frame against the current one) and in
evaluation (the route goal point against the ego):

* ``lateral`` (the paper's): the goal position's normalised lateral coordinate beyond ``threshold`` (0.05).
  With the waypoint normalisation of 2 m that is 0.1 m, so a car 0.1 m off its lane centre on a straight road
  is told "right" or "left" by the command itself: the command then carries the car's lane offset, one bit of
  it, and a policy learns to keep its lane from that bit instead of from its camera (the offset probe,
  results/README.md session 18).
* ``heading``: the goal's heading relative to the ego's beyond ``turn_rad``: the command says where the road
  goes (a turn or a bend), not where the car sits in its lane. A lane-recovery manoeuvre turns the car by at
  most ~0.15 rad (the autopilot's critically damped correction from 1.5 m), a junction turn by ~1.6 rad.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import torch

from vint_adapt.data.sampling import GoalDraw, Sample, SamplingConfig
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.geometry import wrap_angle
from vint_adapt.registry import register_task
from vint_adapt.tasks.base import GoalContext
from vint_adapt.tasks.position import PositionTask

LEFT = 0
RIGHT = 1
STRAIGHT = 2
COMMAND_NAMES = ("left", "right", "straight")  # indexed by the constants above
NUM_COMMANDS = len(COMMAND_NAMES)
LATERAL_THRESHOLD = 0.05  # on the normalised lateral coordinate (paper)
TURN_RAD = 0.3  # heading change of the goal that makes a turn command (rule "heading")
RULES = ("lateral", "heading")


def command_from_lateral(y: float, threshold: float = LATERAL_THRESHOLD) -> int:
    """Command index of a normalised ego-frame lateral coordinate (y left): left, right or straight."""
    if y > threshold:
        return LEFT
    if y < -threshold:
        return RIGHT
    return STRAIGHT


def command_from_heading(delta_yaw: float, turn_rad: float = TURN_RAD) -> int:
    """Command index of the goal's heading relative to the ego's (radians, + = left)."""
    delta = float(wrap_angle(delta_yaw))
    if delta > turn_rad:
        return LEFT
    if delta < -turn_rad:
        return RIGHT
    return STRAIGHT


@dataclass(frozen=True)
class CommandDraw(GoalDraw):
    """A goal draw that keeps the sample's current frame: the heading rule compares the goal's yaw with it."""

    curr_time: int = 0


@register_task("routing")
class RoutingTask(PositionTask):
    """Goal = command index (int64 scalar) of the pose 1.25-1.75 s ahead, by ``rule`` (module doc)."""

    name = "routing"
    default_adapter = "command"
    uses_negatives = False

    def __init__(
        self, min_horizon_s: float = 1.25, max_horizon_s: float = 1.75, threshold: float = LATERAL_THRESHOLD,
        rule: str = "lateral", turn_rad: float = TURN_RAD,
    ) -> None:
        super().__init__(min_horizon_s, max_horizon_s)
        if rule not in RULES:
            raise ValueError(f"routing rule must be one of {RULES}, got '{rule}'")
        if not turn_rad > 0:
            raise ValueError(f"need turn_rad > 0, got {turn_rad}")
        self.threshold, self.rule, self.turn_rad = float(threshold), rule, float(turn_rad)

    def options(self) -> dict:
        """The position task's options, the ``rule`` and its thresholds (routing has no lead of its own)."""
        options = {key: value for key, value in super().options().items() if key != "lead_s"}
        return {**options, "threshold": self.threshold, "rule": self.rule, "turn_rad": self.turn_rad}

    def command(self, goal_pos: np.ndarray, delta_yaw: float) -> int:
        """Command index by the task's rule, from the normalised ego-frame goal position and its relative yaw."""
        if self.rule == "heading":
            return command_from_heading(delta_yaw, self.turn_rad)
        return command_from_lateral(float(goal_pos[1]), self.threshold)

    def draw_goal(self, rng: np.random.Generator, sample: Sample, trajectories: Sequence[Trajectory],
                  goals_index: np.ndarray, config: SamplingConfig) -> CommandDraw:
        """The position task's draw, remembering the sample's current frame."""
        draw = super().draw_goal(rng, sample, trajectories, goals_index, config)
        return CommandDraw(**vars(draw), curr_time=sample.curr_time)

    def training_goal(
        self, draw: GoalDraw, trajectories: Sequence[Trajectory], goal_pos: np.ndarray
    ) -> torch.Tensor:
        """Command index of the drawn future pose, int64 scalar."""
        delta_yaw = 0.0
        if self.rule == "heading":
            if not isinstance(draw, CommandDraw):
                raise ValueError("routing rule 'heading' needs a draw from RoutingTask.draw_goal (it keeps the "
                                 f"sample's frame), got {type(draw).__name__}")
            yaw = trajectories[draw.traj_index].yaw
            delta_yaw = float(yaw[draw.goal_time] - yaw[draw.curr_time])
        return torch.tensor(self.command(goal_pos, delta_yaw), dtype=torch.int64)

    def mirror_goal(self, goal: torch.Tensor) -> torch.Tensor:
        """The mirrored command: left and right swapped, straight kept."""
        swapped = {LEFT: RIGHT, RIGHT: LEFT}.get(int(goal), int(goal))
        return torch.tensor(swapped, dtype=torch.int64)

    def eval_goal(self, ctx: GoalContext) -> torch.Tensor:
        """Command index of the route goal point, int64 scalar."""
        pos = super().eval_goal(ctx).numpy()
        return torch.tensor(self.command(pos, ctx.goal_yaw - ctx.ego_yaw), dtype=torch.int64)
