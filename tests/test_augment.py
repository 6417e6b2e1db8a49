"""Colour augmentation: one transform per sample, shared by its frames and its image goal, seeded, bounded."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from vint_adapt.data.augment import apply_colour_transforms, colour_augment_batch, random_colour_transforms
from vint_adapt.model.vint import ViNT
from vint_adapt.training.module import ViNTModule


def _frames(batch: int, frames: int, seed: int = 0) -> torch.Tensor:
    rng = np.random.default_rng(seed)
    one = torch.from_numpy(rng.integers(0, 256, size=(batch, 3, 12, 10), dtype=np.uint8))
    return one.repeat(1, frames, 1, 1)  # every context frame of a sample is the same picture


def test_identity_and_inversion_maps_are_exact() -> None:
    x = _frames(2, 3)
    eye, zero = torch.eye(3).expand(2, 3, 3), torch.zeros(2, 3)
    assert torch.equal(apply_colour_transforms(x, eye, zero), x)
    assert torch.equal(apply_colour_transforms(x, -eye, torch.ones(2, 3)), 255 - x)
    swap = torch.eye(3)[[2, 1, 0]].expand(2, 3, 3)  # RGB -> BGR, on every frame
    assert torch.equal(apply_colour_transforms(x, swap, zero), x.view(2, 3, 3, 12, 10).flip(2).view(2, 9, 12, 10))


def test_one_transform_per_sample_shared_by_frames_and_goal() -> None:
    obs = _frames(16, 6)
    torch.manual_seed(3)
    out = colour_augment_batch({"obs": obs, "goal": obs[:, :3].clone(), "dist_label": torch.arange(16)}, 1.0)
    frames = out["obs"].view(16, 6, 3, 12, 10)
    assert all(torch.equal(frames[:, k], frames[:, 0]) for k in range(6))  # same map on every context frame
    assert torch.equal(out["goal"], frames[:, 0])  # and on the goal image
    assert torch.equal(out["dist_label"], torch.arange(16))
    changed = (out["obs"].float() - obs.float()).abs().mean(dim=(1, 2, 3))
    assert (changed > 5).float().mean() > 0.8  # strength 1 changes the look of (almost) every sample
    assert len({tuple(m.flatten().tolist()) for m in random_colour_transforms(16, 1.0)[0]}) == 16


def test_seeded_strength_zero_and_bounds() -> None:
    obs = _frames(4, 2)
    batch = {"obs": obs, "goal": torch.randn(4, 2)}
    assert colour_augment_batch(batch, 0.0) is batch
    torch.manual_seed(7)
    a = colour_augment_batch(batch, 0.5)
    torch.manual_seed(7)
    b = colour_augment_batch(batch, 0.5)
    assert torch.equal(a["obs"], b["obs"]) and a["goal"] is batch["goal"]  # a GPS goal passes through
    matrix, offset = random_colour_transforms(1000, 0.2)
    inverted = matrix.sum(dim=(1, 2)) < 0
    assert 0.02 < inverted.float().mean() < 0.09  # brightness inversion with probability s/4
    offset = torch.where(inverted[:, None], 1.0 - offset, offset)
    assert offset.abs().max() <= 0.05 + 1e-6  # offsets within +- s/4
    gains = matrix.abs().amax(dim=2)  # each output row holds one gain (or a grey mix below it)
    assert gains.min() >= 0.9 * 0.299 - 1e-6 and gains.max() <= 1.1 + 1e-6  # gains within 1 +- s/2
    for bad in (-0.1, 1.5, "strong"):
        with pytest.raises(ValueError, match="data.colour_jitter"):
            random_colour_transforms(2, bad)


def test_augmenting_through_the_frozen_feature_cache_is_refused() -> None:
    model = ViNT(context_size=1, mha_num_attention_layers=1)
    with pytest.raises(ValueError, match="data.feature_cache=false"):
        ViNTModule(model, frame_features=torch.zeros(3, 8), colour_jitter=0.5)
    with pytest.raises(ValueError, match="data.colour_jitter"):
        ViNTModule(model, colour_jitter=2.0)
