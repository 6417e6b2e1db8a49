"""Data: trajectory records, official ViNT labels and sampling, the training dataset, frame transforms."""

from __future__ import annotations

from typing import Any

from vint_adapt.data.labels import action_labels
from vint_adapt.data.sampling import SamplingConfig
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.data.transforms import normalize_frames

__all__ = ["SamplingConfig", "Trajectory", "ViNTDataset", "action_labels", "normalize_frames"]


def __getattr__(name: str) -> Any:
    # Lazy, so importing vint_adapt.data (e.g. from a task spec) never pulls the dataset module in.
    if name == "ViNTDataset":
        from vint_adapt.data.dataset import ViNTDataset

        return ViNTDataset
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
