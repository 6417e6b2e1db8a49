"""Process-wide CPU runtime settings that training applies (and the benchmarks, so they measure the same)."""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import signal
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


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with_parent(parent_pid: int | None = None) -> bool:
    """Make this (worker) process receive SIGKILL when its parent dies, however the parent dies (Linux only).

    Called first thing in collection and data-loading workers, so a ``kill -9`` of the main job leaves no
    orphan writing into its folders. ``parent_pid``: when the parent already died before the request took
    effect, exit now. Returns whether the kernel took the request.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        taken = libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        taken = False
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(1)
    return taken


class JobLogFile(logging.FileHandler):
    """Hydra's job-log file handler, with a clear exit when the run folder cannot hold the log.

    Hydra builds it (``hydra.job_logging.handlers.file.class`` in ``conf/config.yaml``) before any job code
    runs; the stock handler's ``PermissionError`` would surface as "Unable to configure handler 'file'" with
    the cause a dozen lines up.
    """

    def __init__(self, filename: str, *args: object, **kwargs: object) -> None:
        try:
            super().__init__(filename, *args, **kwargs)
        except OSError as exc:
            sys.stderr.write(f"error: cannot write the job log {filename}: {exc.strerror or exc}. The run folder "
                             f"must be writable: choose another hydra.run.dir (or fix the folder's permissions)\n")
            raise SystemExit(2) from None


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
