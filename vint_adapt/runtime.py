"""Process-wide CPU runtime settings that training applies (and the benchmarks, so they measure the same)."""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import sys
import warnings

# glibc mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD = -1
_M_MMAP_MAX = -4

_applied = False


def keep_freed_memory() -> bool:
    """Let glibc's malloc keep freed memory for reuse instead of handing it back to the OS (Linux only).

    A ViNT training step at batch 16 allocates activations of up to ~50 MB each. glibc serves blocks that
    big with ``mmap`` and unmaps them when freed, so every step page-faults about a gigabyte of freshly
    zeroed memory: ``F.pad`` on one such tensor took 20 ms where the arithmetic needs 3 (2-core CPU).
    Serving everything from the heap and never trimming it makes later steps reuse the same pages (full
    fine-tune 18.1 -> 20.2 samples/s). Process-wide and idempotent; a no-op (returning False) elsewhere.
    """
    global _applied
    if _applied:
        return True
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # not glibc (e.g. musl): leave the allocator alone
        return False
    _applied = bool(mallopt(_M_MMAP_MAX, 0)) and bool(mallopt(_M_TRIM_THRESHOLD, 1 << 30))
    return _applied


class _DropLightningTips(logging.Filter):
    """Drops Lightning's advertising tips (e.g. to install its cloud logger)."""

    def filter(self, record: logging.LogRecord) -> bool:  # noqa: D102 - logging hook
        return "Tip:" not in record.getMessage()


def configure_logging() -> None:
    """Every Lightning message once, in the job log Hydra set up: Lightning's own console handlers removed (its
    records reach the root handlers instead), its tips and a deprecation warning of its pytree helper silenced.
    Idempotent; called where a Trainer is built."""
    import lightning.pytorch  # noqa: F401 - attaches Lightning's handlers, removed below

    for name in ("lightning", "lightning.pytorch", "lightning.fabric"):
        logger = logging.getLogger(name)
        for handler in list(logger.handlers):
            logger.removeHandler(handler)
        logger.propagate = True
    rank_zero = logging.getLogger("lightning.pytorch.utilities.rank_zero")
    if not any(isinstance(f, _DropLightningTips) for f in rank_zero.filters):
        rank_zero.addFilter(_DropLightningTips())
    warnings.filterwarnings("ignore", message=r".*isinstance\(treespec, LeafSpec\)` is deprecated")
