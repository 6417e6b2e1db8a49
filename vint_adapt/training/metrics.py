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


class DistanceHeadMetrics(Metric):
    """How usable the temporal-distance head is for localisation, over a split's samples.

    - ``{prefix}dist_mae``: mean absolute error in frames against the label, positives only (the goal is
      ahead on the same trajectory);
    - ``{prefix}dist_spearman``: their rank correlation (1: nearer goals always predicted nearer);
    - ``{prefix}dist_negative_auc``: the probability that a negative goal (a random frame of the split) is
      predicted farther than a positive one (0.5: the head cannot tell them apart).

    The predictions are gathered once (one synchronisation under DDP, whatever each process saw) and the
    three figures computed from them, so no process waits on a collective another one skips.
    """

    full_state_update = False
    higher_is_better = None

    def __init__(self, prefix: str, **kwargs) -> None:
        super().__init__(**kwargs)
        self.prefix = prefix
        for name in ("predicted", "label", "negative"):
            self.add_state(name, default=[], dist_reduce_fx="cat")

    def update(self, predicted: torch.Tensor, label: torch.Tensor, negative: torch.Tensor) -> None:
        """Add a batch: predicted and labelled distances ``[B]``, and which goals were negatives ``[B]``."""
        self.predicted.append(predicted.detach().float().reshape(-1))
        self.label.append(label.detach().float().reshape(-1))
        self.negative.append(negative.detach().reshape(-1).float())

    def compute(self) -> dict[str, torch.Tensor]:
        """The three figures (NaN where the samples seen cannot give one: no positives, or one class only)."""
        from torchmetrics.functional import spearman_corrcoef
        from torchmetrics.functional.classification import binary_auroc
        from torchmetrics.utilities import dim_zero_cat

        predicted, label = dim_zero_cat(self.predicted), dim_zero_cat(self.label)
        negative = dim_zero_cat(self.negative).bool()
        positive = ~negative
        nan = torch.tensor(float("nan"))
        count = int(positive.sum())
        out = {"dist_mae": (predicted[positive] - label[positive]).abs().mean() if count else nan,
               "dist_spearman": spearman_corrcoef(predicted[positive], label[positive]) if count > 1 else nan,
               "dist_negative_auc": binary_auroc(predicted, negative.long()) if 0 < count < len(negative) else nan}
        return {f"{self.prefix}{key}": value for key, value in out.items()}
