"""Frozen parts cost nothing twice: per-frame EfficientNet features cached on disk, and a ViNT forward on them.

When the observation encoder is frozen, its pooled features depend only on (encoder weights, frame). Each
dataset frame appears in up to P+1 = 6 context windows and in every epoch, so computing them once and
training on the cache removes the EfficientNet from the training step entirely (forward *and* backward).

Semantics: those of :mod:`vint_adapt.model.freezing`: a frozen encoder gets no gradient and runs wholly in
eval mode (BatchNorm on its running statistics, no drop-connect, no pooled-feature dropout), so its pooled
features are a function of the frame alone, and the image path and the cached path train identically
(tests/test_feature_cache.py checks a few AdamW steps). ``compress_obs_enc`` (the 1280→512 linear) stays
trainable: the cache holds the 1280-wide pooled features, before it.

Typical use::

    freeze_obs_encoder(model)                                             # vint_adapt.model.freezing
    cache = FrameFeatureCache("~/.cache/vint_adapt/features")
    feats = cache.get_or_compute(model.obs_encoder, frames_uint8)        # [N, 1280], N dataset frames
    obs_feats = gather_context(feats, context_frame_index)                # [B, P+1, 1280]
    dist, actions = forward_from_features(model, obs_feats, goal)         # goal as the goal encoder takes it

The image goal encoder sees ``cat(current, goal)`` pairs, so it cannot be cached per frame: pass the current
frame as ``obs_current`` (for adapters such as GPS / command it is ignored and may be ``None``).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from vint_adapt.data.transforms import IMAGENET_MEAN, IMAGENET_STD, normalize_frames
from vint_adapt.model.efficientnet import pooled_conv_features

CACHE_FORMAT_VERSION = 1


# --------------------------------------------------------------------------------------------- fingerprints
def encoder_fingerprint(encoder: nn.Module) -> str:
    """SHA-256 over the encoder's class, every state_dict key, dtype, shape and value (weights and BN stats)."""
    h = hashlib.sha256()
    h.update(f"v{CACHE_FORMAT_VERSION}|{type(encoder).__module__}.{type(encoder).__qualname__}".encode())
    for key, value in encoder.state_dict().items():
        t = value.detach().to("cpu").contiguous().reshape(-1)
        h.update(f"|{key}|{t.dtype}|{tuple(value.shape)}|".encode())
        h.update(t.view(torch.uint8).numpy().tobytes() if t.numel() else b"")
    return h.hexdigest()


def frames_fingerprint(frames: np.ndarray | torch.Tensor) -> str:
    """SHA-256 over the frames' dtype, shape and bytes (plus the normalisation constants used)."""
    array = frames.detach().cpu().numpy() if isinstance(frames, torch.Tensor) else np.asarray(frames)
    array = np.ascontiguousarray(array)
    h = hashlib.sha256()
    h.update(f"{array.dtype}|{array.shape}|{IMAGENET_MEAN}|{IMAGENET_STD}|".encode())
    h.update(memoryview(array).cast("B"))
    return h.hexdigest()


# ------------------------------------------------------------------------------------------------ features
def _check_frames(frames: np.ndarray | torch.Tensor) -> None:
    """Refuse anything but uint8 frames ``[N, H, W, 3]``, naming what was passed."""
    dtype_ok = frames.dtype in (np.uint8, torch.uint8)
    if frames.ndim != 4 or frames.shape[-1] != 3 or not dtype_ok:
        raise ValueError(f"expected uint8 frames [N, H, W, 3], got {frames.dtype} {tuple(frames.shape)}")


def _frames_chunk(frames: np.ndarray | torch.Tensor, start: int, stop: int) -> torch.Tensor:
    """uint8 ``[B, 3, H, W]`` tensor of ``frames[start:stop]``.

    A NumPy chunk is copied: datasets are read-only memory maps, which torch cannot wrap without a warning,
    and copying one batch at a time keeps the whole split off the heap.
    """
    chunk = frames[start:stop]
    tensor = chunk if isinstance(chunk, torch.Tensor) else torch.from_numpy(np.array(chunk))
    return tensor.permute(0, 3, 1, 2)


@torch.no_grad()
def compute_frame_features(
    encoder: nn.Module,
    frames: np.ndarray | torch.Tensor,
    batch_size: int = 256,
    device: torch.device | str | None = None,
) -> torch.Tensor:
    """Pooled features ``[N, C]`` (float32, CPU) of the frozen encoder for uint8 frames ``[N, H, W, 3]``.

    Frames are ImageNet-normalised here exactly as the training batches are. The encoder runs in eval mode
    (its mode is restored afterwards); no dropout is applied (it belongs after the cache).
    """
    frames = frames if isinstance(frames, torch.Tensor) else np.asarray(frames)
    _check_frames(frames)
    device = torch.device(device) if device is not None else next(encoder.parameters()).device
    was_training = encoder.training
    encoder.eval()
    out = []
    try:
        for start in range(0, frames.shape[0], batch_size):
            batch = normalize_frames(_frames_chunk(frames, start, start + batch_size).to(device))
            features = pooled_conv_features(encoder, batch)
            out.append(features.float().cpu())
    finally:
        encoder.train(was_training)
    if not out:
        return torch.zeros(0, int(encoder._fc.in_features))
    return torch.cat(out)


class FrameFeatureCache:
    """On-disk cache of per-frame pooled features, keyed on the encoder's weights and the frames' bytes.

    ``dtype`` is the storage type (float16 halves the disk/RAM; the test suite checks training losses stay
    equal to the uncached path within tolerance for both). Files are written atomically (temp file +
    ``os.replace``), so a crash or a concurrent writer never leaves a truncated entry. Loaded features are
    returned as float32.
    """

    def __init__(self, cache_dir: str | os.PathLike, dtype: torch.dtype = torch.float16) -> None:
        if dtype not in (torch.float16, torch.float32, torch.bfloat16):
            raise ValueError(f"unsupported cache dtype {dtype}")
        self.cache_dir = Path(cache_dir).expanduser()
        self.dtype = dtype
        self.hits = 0
        self.misses = 0

    def key(self, encoder: nn.Module, frames: np.ndarray | torch.Tensor) -> str:
        """The cache key: hash of (encoder weights, frames, storage dtype)."""
        h = hashlib.sha256(f"{encoder_fingerprint(encoder)}|{frames_fingerprint(frames)}|{self.dtype}".encode())
        return h.hexdigest()[:40]

    def path(self, key: str) -> Path:
        return self.cache_dir / f"frame_features_{key}.pt"

    def get_or_compute(
        self,
        encoder: nn.Module,
        frames: np.ndarray | torch.Tensor,
        batch_size: int = 256,
        device: torch.device | str | None = None,
    ) -> torch.Tensor:
        """Features ``[N, C]`` float32 from the cache, computing and storing them on a miss."""
        key = self.key(encoder, frames)
        path = self.path(key)
        if path.exists():
            try:
                entry = torch.load(path, map_location="cpu", weights_only=True)
                if entry.get("key") == key:
                    self.hits += 1
                    return entry["features"].float()
            except Exception:  # a corrupt entry is recomputed and replaced
                pass
        self.misses += 1
        features = compute_frame_features(encoder, frames, batch_size=batch_size, device=device)
        self._atomic_save(path, {"key": key, "features": features.to(self.dtype), "version": CACHE_FORMAT_VERSION})
        return features.to(self.dtype).float()

    def _atomic_save(self, path: Path, entry: dict[str, Any]) -> None:
        from vint_adapt.atomic import atomic_write

        with atomic_write(path) as fh:
            torch.save(entry, fh)


# ------------------------------------------------------------------------------------------ cached forward
def gather_context(features: torch.Tensor, frame_index: torch.Tensor) -> torch.Tensor:
    """Per-frame features ``[N, C]`` and context frame indices ``[B, P+1]`` (oldest→current) → ``[B, P+1, C]``."""
    return features[frame_index.long()]


def encode_observation_features(model: nn.Module, obs_features: torch.Tensor) -> torch.Tensor:
    """Observation tokens ``[B, P+1, D]`` from cached pooled features ``[B, P+1, C]`` (dropout, compress)."""
    batch, frames, width = obs_features.shape
    if frames != model.context_size + 1:
        raise ValueError(f"expected {model.context_size + 1} context frames, got {frames}")
    # frame-major, as ViNT.encode_observations batches the frames, so dropout draws the same mask
    flat = obs_features.transpose(0, 1).reshape(frames * batch, width)
    encoder = model.obs_encoder
    if encoder._global_params.include_top:
        flat = encoder._dropout(flat)  # the encoder's own mode: off for a frozen (eval-mode) encoder
    tokens = model.compress_obs_enc(flat)
    return tokens.reshape(frames, batch, model.obs_encoding_size).transpose(0, 1)


def forward_from_features(
    model: nn.Module, obs_features: torch.Tensor, goal: Any, obs_current: torch.Tensor | None = None
) -> tuple[torch.Tensor, torch.Tensor]:
    """``ViNT.forward`` with cached observation features ``[B, P+1, C]`` in place of the images.

    ``goal`` is what the goal encoder takes; ``obs_current`` (the normalised current frame ``[B, 3, H, W]``)
    is needed only by goal encoders that look at it (the image goal encoder).
    """
    obs_tokens = encode_observation_features(model, obs_features)
    return model.decode(torch.cat([obs_tokens, model.goal_token(obs_current, goal)], dim=1))
