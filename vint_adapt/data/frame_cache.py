"""Packed frame cache: every frame of a split decoded once into one memory-mapped ``uint8 [N, H, W, 3]`` file.

Training then only indexes the memory map and never decodes JPEGs on the hot path. The cache file name
carries a key hashed from the image size and every source file's name, size and mtime, so any change to the
source selects a different file and the cache is rebuilt, never silently stale. Files are written under a
temporary name and ``os.replace``-d into place; older caches of the same split are removed.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image

if TYPE_CHECKING:
    from vint_adapt.data.format import TrajectoryScan

CACHE_VERSION = 1
DEFAULT_DIRNAME = ".vint_adapt_cache"


def cache_key(scans: list[TrajectoryScan], image_size: tuple[int, int]) -> str:
    """Hash of everything the packed frames depend on."""
    digest = hashlib.sha256(f"v{CACHE_VERSION}|{image_size[0]}x{image_size[1]}".encode())
    for scan in scans:
        digest.update(f"|{scan.name}|{len(scan.frames)}".encode())
        for name, size, mtime in scan.frames:
            digest.update(f"|{name}:{size}:{mtime}".encode())
    return digest.hexdigest()


def decode_frame(path: Path, image_size: tuple[int, int]) -> np.ndarray:
    """Decode an image to ``uint8 [H, W, 3]``: centre-crop to the target aspect ratio, then resize (bilinear)."""
    from vint_adapt.data.format import DatasetError

    height, width = image_size
    try:
        with Image.open(path) as img:
            img = img.convert("RGB")
            w, h = img.size
            if (w, h) != (width, height):
                target = width / height
                if abs(w / h - target) > 1e-3:  # crop the longer side, as the official loader does
                    if w / h > target:
                        new_w = int(round(h * target))
                        img = img.crop(((w - new_w) // 2, 0, (w - new_w) // 2 + new_w, h))
                    else:
                        new_h = int(round(w / target))
                        img = img.crop((0, (h - new_h) // 2, w, (h - new_h) // 2 + new_h))
                img = img.resize((width, height), Image.Resampling.BILINEAR)
            return np.asarray(img, dtype=np.uint8)
    except Exception as err:  # noqa: BLE001 - PIL raises many types for corrupt files
        raise DatasetError(f"{path}: unreadable image ({type(err).__name__}: {err})") from err


def default_cache_dir(root: Path) -> Path:
    """``<root>/.vint_adapt_cache`` when writable, else a per-dataset folder under ``~/.cache/vint_adapt``."""
    candidate = Path(root) / DEFAULT_DIRNAME
    try:
        candidate.mkdir(exist_ok=True)
        if os.access(candidate, os.W_OK):
            return candidate
    except OSError:
        pass
    tag = hashlib.sha256(str(Path(root).resolve()).encode()).hexdigest()[:16]
    return Path.home() / ".cache" / "vint_adapt" / "frames" / tag


def load_frames(root: Path, split: str, scans: list[TrajectoryScan], image_size: tuple[int, int],
                cache_dir: str | Path | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Read-only ``[N, H, W, 3]`` frames of ``scans`` (memory-mapped) and trajectory offsets ``[K + 1]``."""
    image_size = (int(image_size[0]), int(image_size[1]))
    lengths = np.array([len(s.frames) for s in scans], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(lengths)])
    total = int(offsets[-1])
    if total == 0:
        return np.zeros((0, *image_size, 3), np.uint8), offsets
    folder = Path(cache_dir) if cache_dir is not None else default_cache_dir(root)
    folder.mkdir(parents=True, exist_ok=True)
    root_tag = hashlib.sha256(str(Path(root).resolve()).encode()).hexdigest()[:8]
    prefix = f"{split}-{image_size[0]}x{image_size[1]}-{root_tag}-"
    key = cache_key(scans, image_size)
    path = folder / f"{prefix}{key[:24]}.npy"
    shape = (total, *image_size, 3)
    if path.is_file():
        try:
            frames = np.load(path, mmap_mode="r")
            if frames.shape == shape and frames.dtype == np.uint8:
                return frames, offsets
        except (OSError, ValueError):
            pass  # damaged: rebuild below
    tmp = folder / f".tmp-{path.name}.{os.getpid()}"
    out = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.uint8, shape=shape)
    try:
        k = 0
        for scan in scans:
            for name, _, _ in scan.frames:
                out[k] = decode_frame(scan.folder / name, image_size)
                k += 1
        out.flush()
        del out
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    for old in folder.glob(f"{prefix}*.npy"):
        if old != path:
            old.unlink(missing_ok=True)
    return np.load(path, mmap_mode="r"), offsets
