"""The Lightning data module: ViNT samples from loaded trajectories, deterministic per (seed, epoch)."""

from __future__ import annotations

import os
from functools import partial
from typing import Any, Iterator, Sequence

import lightning.pytorch as pl
import numpy as np
import torch
from torch.utils.data import DataLoader, Sampler

from vint_adapt.data.dataset import ViNTDataset
from vint_adapt.data.sampling import SamplingConfig, TrainingVariation, window_runs
from vint_adapt.data.trajectory import Trajectory


VALIDATION_WINDOW_GROUP = 8


def trajectory_offsets(trajectories: Sequence[Trajectory]) -> list[int]:
    """Each trajectory's first row in a table of all their frames, in order."""
    return [int(x) for x in np.cumsum([0] + [len(t) for t in trajectories])[:-1]]


def window_groups(dataset: ViNTDataset, size: int) -> list[list[int]]:
    """The dataset's sample indices cut into runs of up to ``size`` consecutive windows of one trajectory
    (:func:`~vint_adapt.data.sampling.window_runs`)."""
    return window_runs([sample.traj_index for sample in dataset.samples], size)


class EpochShuffleSampler(Sampler[int]):
    """A shuffle whose order depends only on (seed, epoch): resuming at an epoch repeats its order.

    With ``window_group`` k > 1 it shuffles runs of k consecutive windows of one trajectory instead of single
    windows, so a batch holds a few such runs and their shared context frames are encoded once per step.
    It also moves the dataset's goal draws to the epoch: Lightning calls ``set_epoch`` before it
    creates the epoch's iterator (and prefetches a batch), which epoch-start hooks come too late for.
    """

    def __init__(self, dataset: ViNTDataset, seed: int, window_group: int = 1) -> None:
        if int(window_group) < 1:
            raise ValueError(f"data.window_group must be >= 1, got {window_group}")
        self.dataset, self.size, self.seed, self.epoch = dataset, len(dataset), seed, 0
        self.window_group = int(window_group)
        self.groups = window_groups(dataset, self.window_group) if window_group > 1 else None

    def set_epoch(self, epoch: int) -> None:
        """Lightning calls this at the start of every epoch."""
        self.epoch = int(epoch)
        self.dataset.set_epoch(self.epoch)

    def __iter__(self) -> Iterator[int]:
        generator = torch.Generator().manual_seed(self.seed * 7_919 + self.epoch)
        if self.groups is None:
            return iter(torch.randperm(self.size, generator=generator).tolist())
        order = torch.randperm(len(self.groups), generator=generator).tolist()
        # full runs first, the shorter trajectory tails last: batches stay aligned with whole runs
        order.sort(key=lambda group: len(self.groups[group]) < self.window_group)
        return iter([index for group in order for index in self.groups[group]])

    def __len__(self) -> int:
        return self.size


class FixedOrderSampler(EpochShuffleSampler):
    """The epoch-0 order of :class:`EpochShuffleSampler`, at every epoch: validation with
    ``limit_val_batches`` then scores the same spread-out samples, with the same goal draws, at every check."""

    def set_epoch(self, epoch: int) -> None:
        """Ignored: the order (and the dataset's goal draws) stay those of epoch 0."""


def collate(items: list[dict[str, Any]]) -> dict[str, Any]:
    """Stack item dicts into a batch dict."""
    return {key: torch.stack([torch.as_tensor(item[key]) for item in items]) for key in items[0]}


def _init_worker(parent_pid: int, worker_id: int) -> None:
    """A data-loading worker: dies with the training process (no orphan after a kill), then Lightning's seeding."""
    from lightning.fabric.utilities.seed import pl_worker_init_function

    from vint_adapt.runtime import die_with_parent

    die_with_parent(parent_pid)
    pl_worker_init_function(worker_id)


class ViNTDataModule(pl.LightningDataModule):
    """Train / val :class:`ViNTDataset` pair sharing one task spec and sampling settings."""

    def __init__(
        self,
        train: Sequence[Trajectory],
        val: Sequence[Trajectory],
        task: Any,
        sampling: SamplingConfig,
        batch_size: int = 16,
        num_workers: int = 0,
        seed: int = 0,
        frame_offsets: tuple[Sequence[int], Sequence[int]] | None = None,
        window_group: int = 1,
        learn_angle: bool = True,
        skip_perturbed: bool = True,
        variation: TrainingVariation | None = None,
        mirror_offset: int | None = None,
    ) -> None:
        """``variation``: how training items are varied (``data.mirror``, ``data.history_dropout``,
        ``data.cross_drive``; validation items never are); ``mirror_offset``: with ``frame_offsets``, the first
        row of the mirrored training frames in that table (by default they get rows past the training frames'
        own)."""
        super().__init__()
        # items carry their frames' rows in a table (the feature cache's, else one per split): shared frames
        # are found by them
        train_offsets, val_offsets = frame_offsets or (trajectory_offsets(train), trajectory_offsets(val))
        if mirror_offset is None and frame_offsets is None:
            mirror_offset = sum(len(t) for t in train)
        options = dict(learn_angle=learn_angle, skip_perturbed=skip_perturbed)
        # a run of window_group windows takes one lateral shift, so its frames stay shared
        self.train_set = ViNTDataset(train, task, sampling, seed=seed, frame_offsets=train_offsets,
                                     variation=variation, mirror_offset=mirror_offset, shift_group=window_group,
                                     **options)
        self.val_set = (ViNTDataset(val, task, sampling, seed=seed + 1, frame_offsets=val_offsets, **options)
                        if val else None)
        if len(self.train_set) == 0:
            raise ValueError("the training split yields no ViNT samples: trajectories too short or too few")
        self.batch_size, self.num_workers, self.seed, self.window_group = batch_size, num_workers, seed, window_group

    def _loader(self, dataset: ViNTDataset, sampler: Sampler | None) -> DataLoader:
        return DataLoader(
            dataset,
            batch_size=self.batch_size,
            sampler=sampler,
            shuffle=False,
            num_workers=self.num_workers,
            collate_fn=collate,
            persistent_workers=self.num_workers > 0,
            worker_init_fn=partial(_init_worker, os.getpid()) if self.num_workers > 0 else None,
            pin_memory=torch.cuda.is_available(),
            drop_last=False,
        )

    def train_dataloader(self) -> DataLoader:  # noqa: D102 - Lightning hook
        return self._loader(self.train_set, EpochShuffleSampler(self.train_set, self.seed, self.window_group))

    def calibration_batches(self, count: int) -> list[dict[str, Any]]:
        """``count`` fixed training batches (the same at every call and after a resume; epoch-0 goal draws)
        for recomputing BatchNorm statistics."""
        order = torch.randperm(len(self.train_set), generator=torch.Generator().manual_seed(self.seed + 0xB0))
        indices = order[: count * self.batch_size].tolist()
        return [collate([self.train_set.item(i, epoch=0) for i in indices[k:k + self.batch_size]])
                for k in range(0, len(indices), self.batch_size)]

    def val_dataloader(self) -> list[DataLoader]:  # noqa: D102 - Lightning hook
        if self.val_set is None or not len(self.val_set):
            return []
        # runs of VALIDATION_WINDOW_GROUP windows whatever the training's window_group: every run validates the
        # same samples (and eval-mode outputs do not depend on how shared frames are encoded)
        return [self._loader(self.val_set, FixedOrderSampler(self.val_set, self.seed + 1, VALIDATION_WINDOW_GROUP))]
