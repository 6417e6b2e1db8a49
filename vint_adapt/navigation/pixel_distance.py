"""A localisation baseline with no learned model: how different the current frame and a node's image look.

Which of the localisation's limits is the distance head's and which the views' own? If the top-down views of
two places are as alike as two views of one place, no image-based localiser can tell them apart; if plain
pixels tell them apart, a learned head that does not has not learned the place. ``PixelDistance`` stands in for
a distance model in :class:`~vint_adapt.navigation.localize.Localizer` (it takes the stacked context and goal
images and returns one score per pair, no waypoints), so the replay scores it exactly as a model:

    python -m vint_adapt.navigation.replay <map> --checkpoint pixels --variants window [--radius 1000]
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

PIXELS = "pixels"  # the replay's --checkpoint value that selects this baseline


class PixelDistance(nn.Module):
    """Mean squared difference between the current frame (the context's last) and the goal image, both
    block-averaged over ``pool`` x ``pool`` pixels first (small shifts of a car or a marking then cost less
    than a different road), times ``scale``: a score that orders nodes like a distance head's frames.
    Returns ``(scores [B, 1], None)``: a distance-only model."""

    def __init__(self, context_size: int = 5, pool: int = 4, scale: float = 100.0) -> None:
        super().__init__()
        self.context_size, self.pool, self.scale = int(context_size), int(pool), float(scale)

    def forward(self, obs: torch.Tensor, goal: torch.Tensor) -> tuple[torch.Tensor, None]:  # noqa: D102
        current = obs[:, -3:]
        a, b = (F.avg_pool2d(x.float(), self.pool, ceil_mode=True) for x in (current, goal))
        return self.scale * (a - b).pow(2).mean(dim=(1, 2, 3))[:, None], None
