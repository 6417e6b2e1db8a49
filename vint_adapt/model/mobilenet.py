"""MobileNetV2 features (Sandler et al., 2018) over any number of stacked frames: GNM's encoders.

GNM stacks its frames on channels (the context, or the context and the goal) and runs one MobileNetV2 over
them, so the only change from the classification network is the stem's input width. Written here from the
paper's layout (no torchvision): a 3x3 stride-2 stem to 32 channels, inverted-residual stages
(expansion t, width c, repeats n, first stride s), a 1x1 conv to 1280, BatchNorm and ReLU6 throughout.
"""

from __future__ import annotations

import torch
from torch import nn

# (expansion t, output channels c, repeats n, stride of the first s): the paper's Table 2
STAGES: tuple[tuple[int, int, int, int], ...] = (
    (1, 16, 1, 1), (6, 24, 2, 2), (6, 32, 3, 2), (6, 64, 4, 2), (6, 96, 3, 1), (6, 160, 3, 2), (6, 320, 1, 1),
)
STEM_WIDTH, LAST_WIDTH = 32, 1280


def conv_bn(c_in: int, c_out: int, kernel: int, stride: int = 1, groups: int = 1, act: bool = True) -> nn.Sequential:
    """Conv (no bias, 'same' padding for odd kernels) + BatchNorm (+ ReLU6)."""
    layers: list[nn.Module] = [nn.Conv2d(c_in, c_out, kernel, stride, kernel // 2, groups=groups, bias=False),
                               nn.BatchNorm2d(c_out)]
    if act:
        layers.append(nn.ReLU6(inplace=True))
    return nn.Sequential(*layers)


class InvertedResidual(nn.Module):
    """Expand (1x1, x t), depthwise 3x3 (stride s), project (1x1, linear); a skip when shapes allow."""

    def __init__(self, c_in: int, c_out: int, stride: int, expansion: int) -> None:
        super().__init__()
        hidden = c_in * expansion
        layers = [conv_bn(c_in, hidden, 1)] if expansion != 1 else []
        layers += [conv_bn(hidden, hidden, 3, stride, groups=hidden), conv_bn(hidden, c_out, 1, act=False)]
        self.block = nn.Sequential(*layers)
        self.skip = stride == 1 and c_in == c_out

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # noqa: D102 - nn.Module
        return x + self.block(x) if self.skip else self.block(x)


class MobileNetV2Features(nn.Module):
    """``[B, 3 * num_images, H, W]`` -> feature map ``[B, 1280, H/32, W/32]``; ``out_channels`` = 1280."""

    def __init__(self, num_images: int = 1) -> None:
        super().__init__()
        layers: list[nn.Module] = [conv_bn(3 * num_images, STEM_WIDTH, 3, stride=2)]
        width = STEM_WIDTH
        for expansion, c_out, repeats, stride in STAGES:
            for i in range(repeats):
                layers.append(InvertedResidual(width, c_out, stride if i == 0 else 1, expansion))
                width = c_out
        layers.append(conv_bn(width, LAST_WIDTH, 1))
        self.features = nn.Sequential(*layers)
        self.out_channels = LAST_WIDTH
        for module in self.modules():  # the usual initialisation of this network
            if isinstance(module, nn.Conv2d):
                nn.init.kaiming_normal_(module.weight, mode="fan_out")
            elif isinstance(module, nn.BatchNorm2d):
                nn.init.ones_(module.weight)
                nn.init.zeros_(module.bias)

    def forward(self, images: torch.Tensor) -> torch.Tensor:  # noqa: D102 - nn.Module
        return self.features(images)
