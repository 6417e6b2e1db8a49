"""Routing-command adapter (ViNT paper, appendix): one learned latent per command → 2-layer MLP."""

from __future__ import annotations

import torch
from torch import nn

from vint_adapt.adapters.gps import two_layer_mlp
from vint_adapt.registry import register_adapter
from vint_adapt.tasks.routing import NUM_COMMANDS


class CommandAdapter(nn.Module):
    """Goal feature from a command index ``[B]`` (left, right, straight); the observation is ignored."""

    def __init__(
        self, token_dim: int, num_commands: int = NUM_COMMANDS, latent_dim: int = 3000, hidden_dim: int | None = None
    ) -> None:
        super().__init__()
        self.feature_dim = int(token_dim)
        self.latents = nn.Embedding(num_commands, latent_dim)
        self.mlp = two_layer_mlp(latent_dim, hidden_dim or token_dim, token_dim)

    def forward(self, obs_current: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        """``goal`` int64 ``[B]`` → ``[B, feature_dim]``."""
        if goal.dim() != 1 or goal.dtype not in (torch.int64, torch.int32):
            raise ValueError(f"command goal must be an integer [B] tensor, got {goal.dtype} {tuple(goal.shape)}")
        return self.mlp(self.latents(goal.long()))


@register_adapter("command")
def build(
    token_dim: int, num_commands: int = NUM_COMMANDS, latent_dim: int = 3000, hidden_dim: int | None = None
) -> CommandAdapter:
    """Command adapter producing ``token_dim`` features (``hidden_dim`` defaults to ``token_dim``)."""
    return CommandAdapter(token_dim, num_commands=num_commands, latent_dim=latent_dim, hidden_dim=hidden_dim)
