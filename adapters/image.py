"""The original ViNT goal encoder: early fusion of the current frame and the goal image."""

from __future__ import annotations

import torch
from efficientnet_pytorch import EfficientNet

from vint_adapt.model.efficientnet import build_efficientnet, feature_dim, pooled_features
from vint_adapt.registry import register_adapter


class ImageGoalEncoder(EfficientNet):
    """A 6-channel EfficientNet over ``cat(current frame, goal image)`` (3 channels with late fusion).

    Subclassing keeps the official parameter names, so ``goal_encoder.*`` checkpoint keys load as they are.
    """

    late_fusion: bool = False

    @property
    def feature_dim(self) -> int:
        """Width of the goal feature before ``compress_goal_enc``."""
        return feature_dim(self)

    def forward(self, obs_current: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:  # type: ignore[override]
        """Goal features [B, 1280] from the normalised current frame and goal image ([B, 3, H, W] each)."""
        images = goal if self.late_fusion else torch.cat([obs_current, goal], dim=1)
        return pooled_features(self, images)


@register_adapter("image")
def build(token_dim: int = 512, encoder: str = "efficientnet-b0", late_fusion: bool = False, arch: str = "vint",
          context_size: int = 5) -> torch.nn.Module:
    """Build the image goal pathway of the model's architecture: ViNT's goal-fusion EfficientNet (``token_dim``
    is set by ``compress_goal_enc``, not here), or GNM's MobileNetV2 over context and goal."""
    if arch == "gnm":
        from vint_adapt.model.gnm import GNMImageGoal

        return GNMImageGoal(context_size)
    net = build_efficientnet(encoder, in_channels=3 if late_fusion else 6, cls=ImageGoalEncoder)
    net.late_fusion = late_fusion
    return net
