"""Lightning checkpoints that are written atomically and checked before a resume reads them."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch
from lightning.fabric.plugins.io.torch_io import TorchCheckpointIO

from vint_adapt.atomic import atomic_write
from vint_adapt.checkpoint import CheckpointError

# what a checkpoint must hold for Lightning to resume the fit (a weights-only one lacks the last two)
RESUME_KEYS = ("state_dict", "optimizer_states", "loops")


class AtomicCheckpointIO(TorchCheckpointIO):
    """``TorchCheckpointIO`` whose saves go through :func:`vint_adapt.atomic.atomic_write`.

    Lightning's own atomic save (2.6) swallows a ``PermissionError`` and can leave a half-written file under
    the final name when the disk fills; here the file is streamed to a temporary beside it and renamed when
    whole, and any failure ends the fit with the path and the cause.
    """

    def save_checkpoint(self, checkpoint: dict[str, Any], path: Any, storage_options: Any | None = None) -> None:
        """Write ``checkpoint`` to ``path`` atomically (no storage options: local files only)."""
        if storage_options is not None:
            raise TypeError(f"{type(self).__name__} takes no storage_options")
        with atomic_write(path) as handle:
            torch.save(checkpoint, handle)


def check_resumable(path: str | Path) -> Path:
    """Fail with a message naming ``path`` (and a good checkpoint beside it) unless a fit can resume from it.

    The file must open as a weights-only torch archive (nothing in it is executed) and hold Lightning's
    training state. Memory-mapped, so a multi-hundred-MB checkpoint is checked without reading it whole.
    """
    path = Path(path)
    problem = _resume_problem(path)
    if problem is None:
        return path
    others = [p for p in sorted(path.parent.glob("*.ckpt")) if p != path and _resume_problem(p) is None]
    hint = (f"a good checkpoint beside it: task.resume={others[-1]}" if others else
            "no other checkpoint in its folder can resume a fit; start the run again in a new hydra.run.dir "
            "(or here with task.overwrite=true)")
    raise CheckpointError(f"cannot resume from {path}: {problem}. {hint}")


def _resume_problem(path: Path) -> str | None:
    """Why a fit cannot resume from ``path``, or None."""
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True, mmap=True)
    except Exception as exc:  # torch raises RuntimeError / UnpicklingError / OSError variants
        reason = str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__
        if "weights_only" in str(exc) or "Unpickl" in type(exc).__name__:
            return f"it holds objects a weights-only load refuses to build (not a Lightning checkpoint of this project?): {reason}"
        return f"the file is damaged or truncated ({type(exc).__name__}: {reason})"
    if not isinstance(payload, dict):
        return f"it holds a {type(payload).__name__}, not a Lightning checkpoint"
    missing = [key for key in RESUME_KEYS if key not in payload]
    if missing:
        return f"it lacks {', '.join(missing)} (a weights-only checkpoint, e.g. best-*.ckpt, cannot resume a fit)"
    return None
