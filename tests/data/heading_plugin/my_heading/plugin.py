# my_heading/my_heading/plugin.py
from dataclasses import dataclass
import torch
from torch import nn
from vint_adapt.data.sampling import GoalDraw
from vint_adapt.tasks.position import PositionTask
from vint_adapt.geometry import wrap_angle

class HeadingAdapter(nn.Module):
    """Goal = the heading change to the goal pose (radians) -> a goal token."""
    def __init__(self, token_dim: int, hidden: int = 256):
        super().__init__()
        self.feature_dim = token_dim
        self.mlp = nn.Sequential(nn.Linear(2, hidden), nn.ReLU(), nn.Linear(hidden, token_dim))
    def forward(self, obs_current, goal):            # goal: [B] float
        return self.mlp(torch.stack([goal.cos(), goal.sin()], dim=-1))

def build_adapter(token_dim: int, hidden: int = 256):
    return HeadingAdapter(token_dim, hidden)

@dataclass(frozen=True)
class HeadingDraw(GoalDraw):
    curr_time: int = 0  # the sample's frame: draw.distance counts waypoint steps, not frames

class HeadingTask(PositionTask):
    name, default_adapter = "heading", "heading"
    def draw_goal(self, rng, sample, trajectories, goals_index, config):
        draw = super().draw_goal(rng, sample, trajectories, goals_index, config)
        return HeadingDraw(**vars(draw), curr_time=sample.curr_time)
    def training_goal(self, draw, trajectories, goal_pos):
        traj = trajectories[draw.traj_index]
        return torch.tensor(float(wrap_angle(traj.yaw[draw.goal_time] - traj.yaw[draw.curr_time])))
    def eval_goal(self, ctx):
        return torch.tensor(float(wrap_angle(ctx.goal_yaw - ctx.ego_yaw)))
