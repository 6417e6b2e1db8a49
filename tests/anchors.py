"""Access to the official-implementation anchors (copied from ../shared/anchors into tests/data/anchors)."""

from __future__ import annotations

import math
from pathlib import Path

import torch

ANCHORS = Path(__file__).parent / "data" / "anchors"


def _uniform(n: int, idx: int) -> torch.Tensor:
    x = torch.sin(torch.arange(n, dtype=torch.float64) * 12.9898 + idx * 78.233) * 43758.5453
    return 2.0 * (x - torch.floor(x)) - 1.0


def fill_by_anchor_recipe(model: torch.nn.Module, anchor: dict) -> dict[str, torch.Tensor]:
    """Fill ``model`` deterministically as the forward anchor's ``recipe`` describes; return its inputs."""
    gain = anchor["GAIN_CONV"]
    state = model.state_dict()
    for idx, (key, tensor) in enumerate(state.items()):
        n = tensor.numel()
        if key.endswith(("num_batches_tracked", "pos_enc")):
            continue
        if key.endswith("running_var"):
            value = torch.ones(n, dtype=torch.float64)
        elif key.endswith("running_mean"):
            value = torch.zeros(n, dtype=torch.float64)
        elif tensor.dim() >= 2:
            encoder = key.startswith(("obs_encoder", "goal_encoder"))
            value = _uniform(n, idx) * (gain if encoder else 1.0) * math.sqrt(3.0 / (n // tensor.shape[0]))
        elif key.endswith("weight"):
            value = 1.0 + 0.1 * _uniform(n, idx)
        else:
            value = 0.02 * _uniform(n, idx)
        tensor.copy_(value.reshape(tensor.shape).to(tensor.dtype))
    model.load_state_dict(state)
    model.eval()

    def wave(fn, shape, f):
        return (0.5 * fn(torch.arange(math.prod(shape), dtype=torch.float64) * f)).reshape(shape)

    return {
        "obs": torch.stack([wave(torch.sin, (18, 64, 85), f) for f in (0.013, 0.071)]).float(),
        "goal": torch.stack([wave(torch.cos, (3, 64, 85), f) for f in (0.029, 0.0031)]).float(),
        "tokens": wave(torch.sin, (2, 7, 512), 0.37).float(),
    }
