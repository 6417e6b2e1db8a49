"""Precise BatchNorm statistics: recompute the running mean / variance of the trained BNs with the final weights.

efficientnet_pytorch's BNs track their running statistics with momentum 0.01 (its ``batch_norm_momentum``
of 0.99), so after a few hundred steps they still average over weights the network no longer has. In eval
mode (validation, closed-loop driving, the frozen-feature cache) a network trained from scratch for a short
run then maps every frame to nearly the same features: measured on the CPU-scale pretraining, the pooled
features' spread across frames was 0.55 in train mode and 0.0002 in eval mode. Recomputing the statistics
as the exact average over a fixed set of training batches, with the weights as they are now, removes that.
Frozen BNs are never touched: a frozen part keeps the statistics it came with.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable, Sequence

import torch
from torch import nn
from torch.nn.modules.batchnorm import _BatchNorm


def trainable_batchnorms(model: nn.Module) -> list[_BatchNorm]:
    """The BatchNorm layers of ``model`` whose affine parameters are being trained."""
    return [m for m in model.modules() if isinstance(m, _BatchNorm) and m.track_running_stats
            and any(p.requires_grad for p in m.parameters())]


@torch.no_grad()
def recalibrate_batchnorm(model: nn.Module, batches: Iterable[Any] | Sequence[Any], forward: Callable[[Any], Any],
                          norms: list[_BatchNorm] | None = None) -> int:
    """Reset ``norms`` (default: the trainable BNs) and refill their statistics over ``batches``.

    ``forward(batch)`` runs the model on one batch. Only the BNs run in train mode (batch statistics, the
    cumulative average ``momentum=None``); everything else runs in eval mode, as at inference (no dropout,
    no drop-connect). Modes and momenta are restored afterwards. Returns the number of batches used.
    """
    norms = trainable_batchnorms(model) if norms is None else norms
    if not norms:
        return 0
    batches = list(batches)  # read them all before the statistics are reset: a failing loader loses nothing
    if not batches:
        raise ValueError("BatchNorm recalibration got no batches")
    modes = {m: m.training for m in model.modules()}
    momenta = [bn.momentum for bn in norms]
    count = 0
    try:
        model.eval()
        for bn in norms:
            bn.reset_running_stats()
            bn.momentum = None
            bn.train()
        for batch in batches:
            forward(batch)
            count += 1
    finally:
        for bn, momentum in zip(norms, momenta):
            bn.momentum = momentum
        for module, mode in modes.items():
            module.training = mode
    return count


def recalibrate_frozen_obs_encoder(model: nn.Module, frames: torch.Tensor, batch_size: int) -> int:
    """AdaBN (Li et al., 2016): the frozen observation encoder's BN statistics re-estimated on ``frames``.

    ``frames``: uint8 ``[N, 3, H, W]``, the run's own training frames. Only statistics change, no weight: a
    backbone pretrained on other looks keeps what it learned, but normalises the new look's activations by
    the new look's statistics (with the source statistics, a target frame's features barely vary across
    frames; results/README.md, session 11). The frames go in ``batch_size`` at a time, in the order given
    (mix the trajectories: one trajectory's frames give narrower batch statistics). Returns the batch count.
    """
    from vint_adapt.data.transforms import normalize_frames
    from vint_adapt.model.efficientnet import pooled_features

    encoder = model.obs_encoder
    norms = [m for m in encoder.modules() if isinstance(m, _BatchNorm) and m.track_running_stats]
    batches = [frames[k:k + batch_size] for k in range(0, len(frames), batch_size)]
    return recalibrate_batchnorm(encoder, batches, lambda b: pooled_features(encoder, normalize_frames(b)), norms)
