"""The Lightning data module: ViNT samples from loaded trajectories, deterministic per (seed, epoch)."""

from __future__ import annotations

from typing import Any, Iterator, Sequence

import lightning.pytorch as pl
import torch
from torch.utils.data import DataLoader, Sampler

from vint_adapt.data.dataset import ViNTDataset
from vint_adapt.data.trajectory import Trajectory


class EpochShuffleSampler(Sampler[int]):
    """A shuffle whose order depends only on (seed, epoch): resuming at an epoch repeats its order.

    It also moves the dataset's goal draws to the epoch: Lightning calls ``set_epoch`` before it
    creates the epoch's iterator (and prefetches a batch), which epoch-start hooks come too late for.
    """

    def __init__(self, dataset: ViNTDataset, seed: int) -> None:
        self.dataset, self.size, self.seed, self.epoch = dataset, len(dataset), seed, 0

    def set_epoch(self, epoch: int) -> None:
        """Lightning calls this at the start of every epoch."""
        self.epoch = int(epoch)
        self.dataset.set_epoch(self.epoch)

    def __iter__(self) -> Iterator[int]:
        generator = torch.Generator().manual_seed(self.seed * 7_919 + self.epoch)
        return iter(torch.randperm(self.size, generator=generator).tolist())

    def __len__(self) -> int:
        return self.size


def collate(items: list[dict[str, Any]]) -> dict[str, Any]:
    """Stack item dicts into a batch dict."""
    return {key: torch.stack([torch.as_tensor(item[key]) for item in items]) for key in items[0]}


class ViNTDataModule(pl.LightningDataModule):
    """Train / val :class:`ViNTDataset` pair sharing one task spec and sampling settings."""

    def __init__(
        self,
        train: Sequence[Trajectory],
        val: Sequence[Trajectory],
        task: Any,
        sampling: dict[str, Any],
        batch_size: int = 16,
        num_workers: int = 0,
        seed: int = 0,
        frame_offsets: tuple[Sequence[int], Sequence[int]] | None = None,
    ) -> None:
        super().__init__()
        train_offsets, val_offsets = frame_offsets if frame_offsets is not None else (None, None)
        self.train_set = ViNTDataset(train, task, seed=seed, frame_offsets=train_offsets, **sampling)
        self.val_set = ViNTDataset(val, task, seed=seed + 1, frame_offsets=val_offsets, **sampling) if val else None
        if len(self.train_set) == 0:
            raise ValueError("the training split yields no ViNT samples: trajectories too short or too few")
        self.batch_size, self.num_workers, self.seed = batch_size, num_workers, seed

    def _loader(self, dataset: ViNTDataset, sampler: Sampler | None) -> DataLoader:
        return DataLoader(
            dataset,
            batch_size=self.batch_size,
            sampler=sampler,
            shuffle=False,
            num_workers=self.num_workers,
            collate_fn=collate,
            persistent_workers=self.num_workers > 0,
            pin_memory=torch.cuda.is_available(),
            drop_last=False,
        )

    def train_dataloader(self) -> DataLoader:  # noqa: D102 - Lightning hook
        return self._loader(self.train_set, EpochShuffleSampler(self.train_set, self.seed))

    def calibration_batches(self, count: int) -> list[dict[str, Any]]:
        """``count`` fixed training batches (the same at every call and after a resume; epoch-0 goal draws)
        for recomputing BatchNorm statistics."""
        order = torch.randperm(len(self.train_set), generator=torch.Generator().manual_seed(self.seed + 0xB0))
        indices = order[: count * self.batch_size].tolist()
        return [collate([self.train_set.item(i, epoch=0) for i in indices[k:k + self.batch_size]])
                for k in range(0, len(indices), self.batch_size)]

    def val_dataloader(self) -> list[DataLoader]:  # noqa: D102 - Lightning hook
        return [self._loader(self.val_set, None)] if self.val_set is not None and len(self.val_set) else []
