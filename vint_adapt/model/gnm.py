"""GNM (Shah et al., ICRA 2023), the lower-capacity navigation model of the paper's comparison table.

Layout, as the official ``gnm.py`` builds it (written here): one MobileNetV2 over the P+1 context frames stacked
on channels, another over the context and the goal image stacked (P+2 frames); each pooled and compressed by a
ReLU layer to ``obs_encoding_size`` (1024 in the release); the two codes concatenated, then Linear 2048 -> 256
-> 32 (ReLU) to a distance head and a waypoint head with ViNT's outputs (cumulative positions, unit angle).
No Transformer and no per-frame tokens: a frame is never encoded on its own.

Same interface as :class:`~vint_adapt.ViNT` (``forward(obs_img, goal)``, ``set_goal_encoder``, the module
names ``obs_encoder`` / ``compress_obs_enc`` / ``goal_encoder`` / ``compress_goal_enc`` / ``decoder`` /
``dist_predictor`` / ``action_predictor``, so freezing groups and adapter saving work as they are). Adapting
it to a new goal modality replaces its goal pathway (``goal_encoder`` + ``compress_goal_enc``) with the same
registered adapters ViNT takes: their feature is compressed to the goal code instead of a goal token. The
image pathway sees the whole context (``sees_context``); every other adapter gets the current frame, as in ViNT.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import torch
import torch.nn.functional as F
from torch import nn

from vint_adapt.model.mobilenet import MobileNetV2Features
from vint_adapt.model.vint import waypoints_from_deltas

HIDDEN = (256, 32)


@dataclass
class GNMConfig:
    """Constructor arguments of :class:`GNM` (the official names and released defaults)."""

    context_size: int = 5
    len_traj_pred: int = 5
    learn_angle: bool = True
    obs_encoding_size: int = 1024
    arch: str = "gnm"


class GNMImageGoal(nn.Module):
    """GNM's goal pathway for image goals: a MobileNetV2 over the context frames and the goal stacked."""

    sees_context = True

    def __init__(self, context_size: int) -> None:
        super().__init__()
        self.net = MobileNetV2Features(num_images=context_size + 2)
        self.feature_dim = self.net.out_channels

    def forward(self, obs_img: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        """Pooled features ``[B, 1280]`` of the normalised context ``[B, 3(P+1), H, W]`` and goal ``[B, 3, H, W]``."""
        return F.adaptive_avg_pool2d(self.net(torch.cat([obs_img, goal], dim=1)), 1).flatten(1)


class GNM(nn.Module):
    """GNM: ``forward(obs_img [B, 3(P+1), H, W], goal) -> (dist [B, 1], actions [B, H, 4 or 2])``."""

    def __init__(self, context_size: int = 5, len_traj_pred: int = 5, learn_angle: bool = True,
                 obs_encoding_size: int = 1024, goal_encoder: nn.Module | None = None, **ignored: Any) -> None:
        super().__init__()
        self.config = GNMConfig(context_size, len_traj_pred, learn_angle, obs_encoding_size)
        self.context_size, self.len_traj_pred, self.learn_angle = context_size, len_traj_pred, learn_angle
        self.num_action_params = 4 if learn_angle else 2
        self.obs_encoding_size = obs_encoding_size
        self.obs_encoder = MobileNetV2Features(num_images=context_size + 1)
        self.compress_obs_enc = nn.Sequential(nn.Linear(self.obs_encoder.out_channels, obs_encoding_size), nn.ReLU())
        self.set_goal_encoder(goal_encoder if goal_encoder is not None else GNMImageGoal(context_size))
        self.decoder = nn.Sequential(nn.Linear(2 * obs_encoding_size, HIDDEN[0]), nn.ReLU(),
                                     nn.Linear(*HIDDEN), nn.ReLU())
        self.dist_predictor = nn.Sequential(nn.Linear(HIDDEN[-1], 1))
        self.action_predictor = nn.Sequential(nn.Linear(HIDDEN[-1], len_traj_pred * self.num_action_params))

    def set_goal_encoder(self, goal_encoder: nn.Module) -> None:
        """Swap the goal pathway: ``goal_encoder`` and a fresh ReLU compression of its feature to the goal code."""
        self.goal_encoder = goal_encoder
        self.compress_goal_enc = nn.Sequential(nn.Linear(goal_encoder.feature_dim, self.obs_encoding_size), nn.ReLU())

    def decoder_mlp(self) -> list[nn.Linear]:
        """The decoder MLP's Linear layers, each followed by a ReLU (:mod:`.dormant`)."""
        return [m for m in self.decoder if isinstance(m, nn.Linear)]

    def output_heads(self) -> list[nn.Linear]:
        """The Linears that read the decoder MLP's last layer: distance, then waypoints."""
        return [self.dist_predictor[0], self.action_predictor[0]]

    def config_dict(self) -> dict[str, Any]:
        """The constructor arguments as a plain dict, with ``arch: gnm`` (stored beside the weights)."""
        return asdict(self.config)

    def encode_goal(self, obs_img: torch.Tensor, goal: Any) -> torch.Tensor:
        """The goal code ``[B, obs_encoding_size]``: the image pathway sees the context, adapters the current frame."""
        seen = obs_img if getattr(self.goal_encoder, "sees_context", False) else obs_img[:, 3 * self.context_size:]
        return self.compress_goal_enc(self.goal_encoder(seen, goal))

    def forward(self, obs_img: torch.Tensor, goal: Any) -> tuple[torch.Tensor, torch.Tensor]:  # noqa: D102
        observed = self.compress_obs_enc(F.adaptive_avg_pool2d(self.obs_encoder(obs_img), 1).flatten(1))
        z = self.decoder(torch.cat([observed, self.encode_goal(obs_img, goal)], dim=1))
        raw = self.action_predictor(z).reshape(-1, self.len_traj_pred, self.num_action_params)
        return self.dist_predictor(z), waypoints_from_deltas(raw)
