"""Batch-side image transforms (frames stay uint8 in the dataset and are normalised on the device)."""

from __future__ import annotations

import numpy as np
import torch

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


def normalize_frames(x: torch.Tensor) -> torch.Tensor:
    """ImageNet-normalise stacked RGB frames ``[..., 3k, H, W]`` (uint8 0..255 or float 0..1).

    Each group of 3 channels is one frame; the result is float32 on ``x``'s device.
    """
    if x.dim() < 3 or x.shape[-3] % 3 != 0:
        raise ValueError(f"expected [..., 3k, H, W] frames, got shape {tuple(x.shape)}")
    frames = x.shape[-3] // 3
    if x.dtype == torch.uint8:
        x = x.to(torch.float32) / 255.0
    else:
        x = x.to(torch.float32)
    mean = torch.tensor(IMAGENET_MEAN, dtype=torch.float32, device=x.device).repeat(frames)
    std = torch.tensor(IMAGENET_STD, dtype=torch.float32, device=x.device).repeat(frames)
    return (x - mean[:, None, None]) / std[:, None, None]


def frames_to_channels(frames: np.ndarray) -> torch.Tensor:
    """Stack uint8 frames ``[k, H, W, 3]`` (oldest first) into a uint8 tensor ``[3k, H, W]``."""
    frames = np.asarray(frames)
    if frames.ndim != 4 or frames.shape[-1] != 3 or frames.dtype != np.uint8:
        raise ValueError(f"expected uint8 [k, H, W, 3] frames, got {frames.dtype} {frames.shape}")
    k, h, w, _ = frames.shape
    chw = np.ascontiguousarray(frames.transpose(0, 3, 1, 2)).reshape(3 * k, h, w)
    return torch.from_numpy(chw)


def distinct_frames(obs: torch.Tensor, frame_keys: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The distinct frames of a batch of stacked contexts, and where each sample's frames are among them.

    ``obs`` [B, 3(P+1), H, W] and ``frame_keys`` [B, P+1] (an id per frame, equal ids = the same frame) ->
    ``(frames [N, 3, H, W], context_index [B, P+1])`` with ``frames[context_index[b]]`` = sample b's frames.
    """
    batch, frames_per_sample = frame_keys.shape
    flat = obs.reshape(batch * frames_per_sample, -1, *obs.shape[-2:])
    keys, inverse = torch.unique(frame_keys.reshape(-1), return_inverse=True)
    positions = torch.arange(inverse.numel(), device=inverse.device)
    first = torch.full((keys.numel(),), inverse.numel(), dtype=positions.dtype, device=inverse.device)
    first.scatter_reduce_(0, inverse, positions, reduce="amin")  # each key's first occurrence in the batch
    return flat[first], inverse.reshape(batch, frames_per_sample)


def frame_keys(batch: dict[str, torch.Tensor]) -> torch.Tensor:
    """One id per context frame of a batch (equal ids = the same pixels), for :func:`distinct_frames`: the
    frames' rows in the per-frame table (``obs_index``), told apart by ``view_shift`` (pixels, turn steps) when
    the items carry one (``data.lateral_shift`` / ``data.heading_shift``: a moved frame shows other pixels than
    its row)."""
    rows = batch["obs_index"]
    if "view_shift" not in batch:
        return rows
    view = batch["view_shift"].to(rows.dtype)[:, None, :].expand(*rows.shape, -1)
    table = torch.cat([rows[..., None], view], dim=-1).reshape(-1, 1 + view.shape[-1])
    return torch.unique(table, dim=0, return_inverse=True)[1].reshape(rows.shape)
