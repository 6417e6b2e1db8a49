"""torchmetrics aggregation of the ViNT loss values per split (``train/...``, ``val/...``)."""

from __future__ import annotations

import warnings

import torch
from torchmetrics import MeanAbsoluteError, Metric, MetricCollection, SpearmanCorrCoef
from torchmetrics.classification import BinaryAUROC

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


class DistanceHeadMetrics(torch.nn.Module):
    """How usable the temporal-distance head is for localisation, over a split's samples.

    - ``{prefix}dist_mae``: mean absolute error in frames against the label, positives only (the goal is
      ahead on the same trajectory);
    - ``{prefix}dist_spearman``: their rank correlation (1: nearer goals always predicted nearer);
    - ``{prefix}dist_negative_auc``: the probability that a negative goal (a random frame of the split) is
      predicted farther than a positive one (0.5: the head cannot tell them apart).
    """

    def __init__(self, prefix: str) -> None:
        super().__init__()
        self.prefix = prefix
        with warnings.catch_warnings():  # it keeps every prediction: a few thousand per validation here
            warnings.filterwarnings("ignore", message=".*will save all targets and predictions")
            self.mae, self.spearman, self.auc = MeanAbsoluteError(), SpearmanCorrCoef(), BinaryAUROC()
        self.positives = self.negatives = 0

    def update(self, predicted: torch.Tensor, label: torch.Tensor, negative: torch.Tensor) -> None:
        """Add a batch: predicted and labelled distances ``[B]``, and which goals were negatives ``[B]``."""
        predicted, label, negative = predicted.detach().float().reshape(-1), label.float().reshape(-1), negative.bool()
        positive = ~negative
        if positive.any():
            self.mae.update(predicted[positive], label[positive])
            self.spearman.update(predicted[positive], label[positive])
        self.auc.update(predicted, negative.long())
        self.positives += int(positive.sum())
        self.negatives += int(negative.sum())

    def compute(self) -> dict[str, torch.Tensor]:
        """The three figures (NaN where the samples seen cannot give one: no positives, or one class only)."""
        nan = torch.tensor(float("nan"))
        out = {"dist_mae": self.mae.compute() if self.positives else nan,
               "dist_spearman": self.spearman.compute() if self.positives > 1 else nan,
               "dist_negative_auc": self.auc.compute() if self.positives and self.negatives else nan}
        return {f"{self.prefix}{key}": value for key, value in out.items()}

    def reset(self) -> None:
        """Forget every batch (at the start of each validation)."""
        for metric in (self.mae, self.spearman, self.auc):
            metric.reset()
        self.positives = self.negatives = 0
