"""Atomic file writes: every output of the project (checkpoints, ``model.pt``, datasets, results) goes through here.

A file is written to a temporary name in its own folder, flushed and fsync'ed, given the usual mode (0666 less
the umask, like any ``open``), and renamed over its final name. A reader therefore sees the old file or the
whole new one, never a truncated one under the final name, and a write that fails (full disk, no permission)
raises :class:`WriteError` naming the file and the cause, leaving no temporary behind.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

# temporaries start with this prefix; dataset readers skip such names and writers remove leftovers
TMP_PREFIX = ".tmp-"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()


class WriteError(OSError):
    """An output file could not be written (the message names the file and the cause); nothing took its name."""


@contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "wb", newline: str | None = None) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path`` for writing; on a clean exit it replaces ``path`` atomically.

    Any failure (in the caller's block or in the write itself) removes the temporary; an ``OSError`` becomes a
    :class:`WriteError` that names ``path``.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f"{TMP_PREFIX}{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise WriteError(f"cannot write {path}: {exc.strerror or exc}") from exc
    try:
        with os.fdopen(fd, mode, newline=newline) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, _FILE_MODE)  # mkstemp makes 0600 files
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError) and not isinstance(exc, WriteError):
            raise WriteError(f"cannot write {path}: {exc.strerror or exc}") from exc
        raise
    _sync_folder(path.parent)


def _sync_folder(folder: Path) -> None:
    """Make the rename itself durable (best effort: not every file system lets a folder be fsync'ed)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Atomically write ``data`` to ``path``."""
    with atomic_write(path) as handle:
        handle.write(data)
    return Path(path)


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Atomically write ``text`` (UTF-8) to ``path``."""
    return write_bytes(path, text.encode("utf-8"))


def write_json(path: str | os.PathLike, obj: Any, indent: int = 2) -> Path:
    """Atomically write ``obj`` as JSON (objects JSON cannot hold are written as their ``str``)."""
    return write_text(path, json.dumps(obj, indent=indent, default=str) + "\n")


def save_image(image: Any, path: str | os.PathLike, **options: Any) -> Path:
    """Atomically save a PIL image (format from the suffix; ``options`` go to ``Image.save``, e.g. a GIF's frames)."""
    from PIL import Image

    path = Path(path)
    image_format = Image.registered_extensions().get(path.suffix.lower())
    if image_format is None:
        raise ValueError(f"{path}: no image format for the suffix '{path.suffix}'")
    with atomic_write(path) as handle:
        image.save(handle, format=image_format, **options)
    return path


def save_figure(figure: Any, path: str | os.PathLike, **options: Any) -> Path:
    """Atomically save a matplotlib figure (format from the suffix; ``options`` go to ``savefig``)."""
    path = Path(path)
    with atomic_write(path) as handle:
        figure.savefig(handle, format=path.suffix.lstrip(".") or "png", **options)
    return path


def remove_temporaries(folder: str | os.PathLike) -> list[Path]:
    """Delete the ``.tmp-*`` files and folders a killed writer left in ``folder``; returns what was removed."""
    removed = []
    for entry in sorted(Path(folder).glob(f"{TMP_PREFIX}*")):
        if entry.is_dir():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)
        removed.append(entry)
    return removed


class FolderBusyError(RuntimeError):
    """Another live process is writing the folder (the message names it and the process)."""


@contextmanager
def exclusive_writer(folder: str | os.PathLike, timeout: float | None = None) -> Iterator[Path]:
    """Hold the write lock of ``folder`` (``flock`` on ``.<name>.lock`` beside it) for the block.

    A second writer of the same folder waits for the first (logging who holds it) and fails with
    :class:`FolderBusyError` after ``timeout`` seconds (None: waits as long as it takes). The kernel drops the
    lock when its holder dies, however it dies, so a rerun after a kill proceeds at once — unless a process of
    the killed run (a worker sharing the lock) is still alive, which it then never races.
    """
    import fcntl
    import logging
    import time

    folder = Path(folder)
    folder.parent.mkdir(parents=True, exist_ok=True)
    path = folder.parent / f".{folder.name}.lock"  # beside, not in: a folder refused as foreign stays untouched
    handle = open(path, "a+")
    try:
        started, warned = time.monotonic(), False
        while True:
            try:
                fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                handle.seek(0)
                holder = handle.read().strip() or "unknown"
                waited = time.monotonic() - started
                if timeout is not None and waited >= timeout:
                    raise FolderBusyError(f"{folder} is being written by another process (pid {holder}); "
                                          f"waited {waited:.0f} s. Wait for it to finish or stop it") from None
                if not warned:
                    logging.getLogger(__name__).warning("%s is being written by pid %s: waiting for it", folder, holder)
                    warned = True
                time.sleep(0.2)
        handle.seek(0)
        handle.truncate()
        handle.write(str(os.getpid()))
        handle.flush()
        yield path
    finally:
        handle.close()  # releases the lock (when no forked worker still holds the same descriptor)
