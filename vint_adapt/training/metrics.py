"""torchmetrics aggregation of the ViNT loss values per split (``train/...``, ``val/...``)."""

from __future__ import annotations

import torch
from torchmetrics import Metric, MetricCollection

from vint_adapt.training.loss import loss_keys


class BatchWeightedMean(Metric):
    """Mean of one value from :func:`~vint_adapt.training.loss.compute_losses`, weighted by batch size.

    ``update(losses, batch_size)`` takes the whole loss dict and picks ``key``, so one
    :class:`MetricCollection` update feeds every metric. Weighting by batch size (rather than the
    official per-batch mean) keeps a short last batch from counting as much as a full one.
    """

    full_state_update = False
    higher_is_better = None

    def __init__(self, key: str, **kwargs) -> None:
        super().__init__(**kwargs)
        self.key = key
        self.add_state("total", default=torch.tensor(0.0, dtype=torch.float32), dist_reduce_fx="sum")
        self.add_state("weight", default=torch.tensor(0.0, dtype=torch.float32), dist_reduce_fx="sum")

    def update(self, losses: dict[str, torch.Tensor], batch_size: int) -> None:
        """Add this batch's value of ``key`` with weight ``batch_size``."""
        value = losses[self.key].detach().to(device=self.total.device, dtype=torch.float32)
        self.total += value * batch_size
        self.weight += batch_size

    def compute(self) -> torch.Tensor:
        """Weighted mean over all batches since the last reset."""
        return self.total / self.weight


def make_loss_metrics(prefix: str, learn_angle: bool = True) -> MetricCollection:
    """One metric per official loss value, named ``{prefix}{key}`` (e.g. ``make_loss_metrics("val/")``)."""
    return MetricCollection(
        {key: BatchWeightedMean(key) for key in loss_keys(learn_angle)},
        prefix=prefix,
        compute_groups=False,
    )
