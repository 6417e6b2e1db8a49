"""EfficientNet encoders exactly as the official ViNT builds them (efficientnet_pytorch, static padding)."""

from __future__ import annotations

import torch
from efficientnet_pytorch import EfficientNet

SUPPORTED_ENCODERS = ("efficientnet-b0", "efficientnet-b1", "efficientnet-b2", "efficientnet-b3")


def build_efficientnet(name: str, in_channels: int, cls: type[EfficientNet] = EfficientNet) -> EfficientNet:
    """Build an untrained ``efficientnet_pytorch`` network with the official ViNT settings.

    ``cls`` lets a subclass (the image goal encoder) be built with identical parameters and keys.
    """
    if name not in SUPPORTED_ENCODERS:
        raise ValueError(f"unknown obs_encoder '{name}'; choose one of {', '.join(SUPPORTED_ENCODERS)}")
    return cls.from_name(name, in_channels=in_channels)


def pooled_conv_features(net: EfficientNet, images: torch.Tensor) -> torch.Tensor:
    """Convolutional features, global-average pooled and flattened, before ViNT's dropout: [B, C]."""
    return net._avg_pooling(net.extract_features(images)).flatten(start_dim=1)


def pooled_features(net: EfficientNet, images: torch.Tensor) -> torch.Tensor:
    """Convolutional features, global-average pooled, flattened and dropped out as ViNT does: [B, C]."""
    if net._global_params.include_top:
        return net._dropout(pooled_conv_features(net, images))
    return net._avg_pooling(net.extract_features(images))


def feature_dim(net: EfficientNet) -> int:
    """Width of :func:`pooled_features` (1280 for B0)."""
    return int(net._fc.in_features)
