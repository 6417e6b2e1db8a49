"""GPS goal adapter (ViNT paper, appendix): learned latent ⊕ ego-frame goal (x, y) → 2-layer MLP."""

from __future__ import annotations

import torch
from torch import nn

from vint_adapt.registry import register_adapter


def two_layer_mlp(in_dim: int, hidden_dim: int, out_dim: int) -> nn.Sequential:
    """``Linear → ReLU → Linear``, the adapters' goal-token head."""
    return nn.Sequential(nn.Linear(in_dim, hidden_dim), nn.ReLU(), nn.Linear(hidden_dim, out_dim))


LATENT_INIT_STD = 0.01


class GPSAdapter(nn.Module):
    """Goal feature from a normalised ego-frame position ``[B, 2]``; the observation is ignored."""

    def __init__(self, token_dim: int, latent_dim: int = 3000, hidden_dim: int | None = None) -> None:
        super().__init__()
        self.feature_dim = int(token_dim)
        # small init: a unit-variance latent of 3000 dims would drown the 2 goal inputs in the first layer
        # (tokens of goals 2 m apart then differ by ~4 %, and the decoder learns to ignore the goal)
        self.latent = nn.Parameter(LATENT_INIT_STD * torch.randn(latent_dim))
        self.mlp = two_layer_mlp(latent_dim + 2, hidden_dim or token_dim, token_dim)

    def forward(self, obs_current: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        """``goal`` float ``[B, 2]`` → ``[B, feature_dim]``."""
        if goal.dim() != 2 or goal.shape[-1] != 2:
            raise ValueError(f"GPS goal must be [B, 2], got {tuple(goal.shape)}")
        goal = goal.to(self.latent.dtype)
        latent = self.latent.expand(goal.shape[0], -1)
        return self.mlp(torch.cat([latent, goal], dim=-1))


@register_adapter("gps")
def build(token_dim: int, latent_dim: int = 3000, hidden_dim: int | None = None) -> GPSAdapter:
    """GPS adapter producing ``token_dim`` features (``hidden_dim`` defaults to ``token_dim``)."""
    return GPSAdapter(token_dim, latent_dim=latent_dim, hidden_dim=hidden_dim)
