"""Checkpoint formats: the one module that reads and writes model weights.

* **Official ViNT files** (``vint.pth`` as released or written by the official trainer): a torch zip archive
  whose pickle holds ``{"epoch", "model": <pickled nn.Module, maybe DataParallel>, "optimizer", ...}``;
  NoMaD-style files hold a bare state_dict. :func:`load_official_checkpoint` reads both without the official
  code installed and without executing anything from the file (see :mod:`vint_adapt.safe_pickle`).
* **vint_adapt files**: a weights-only dict (``torch.load(weights_only=True)`` reads it) with the model config,
  the goal-encoder spec and the state_dict, so a backbone is rebuilt without pickled classes.
"""

from __future__ import annotations

import os
import sys
import zipfile
from collections import OrderedDict
from pathlib import Path
from typing import Any, Mapping

import torch
from torch import nn

from vint_adapt.safe_pickle import RestrictedUnpickler, StubObject, UnsafePickleError

FORMAT_TAG = "vint_adapt.checkpoint/1"

# Classes an official checkpoint pickles; they become inert stubs, never imported.
OFFICIAL_STUB_PREFIXES = (
    "vint_train.",
    "train.vint_train.",
    "efficientnet_pytorch.",
    "warmup_scheduler.",
    "diffusion_policy.",
    "diffusers.",
    "torch.nn.modules.",
    "torch.nn.parallel.",
    "torch.nn.functional.",  # activation functions stored as attributes, never called here
    "torch._C._nn.",
    "torch.optim.",
)

_STORAGE_DTYPES = {
    "FloatStorage": torch.float32,
    "DoubleStorage": torch.float64,
    "HalfStorage": torch.float16,
    "BFloat16Storage": torch.bfloat16,
    "LongStorage": torch.int64,
    "IntStorage": torch.int32,
    "ShortStorage": torch.int16,
    "CharStorage": torch.int8,
    "ByteStorage": torch.uint8,
    "BoolStorage": torch.bool,
}


class CheckpointError(ValueError):
    """A checkpoint could not be read or does not fit the model; the message says which file and key."""


class _StorageType:
    """What ``torch.FloatStorage`` etc. resolve to while unpickling: just the element dtype."""

    def __init__(self, dtype: torch.dtype) -> None:
        self.dtype = dtype


def _rebuild_tensor(storage: torch.Tensor, offset: int, size: tuple, stride: tuple, *_: Any) -> torch.Tensor:
    return torch.as_strided(storage, tuple(size), tuple(stride), offset).clone()


def _rebuild_parameter(data: torch.Tensor, requires_grad: bool, *_: Any) -> torch.Tensor:
    return data


def _rebuild_from_type(func: Any, new_type: Any, args: tuple, state: Any) -> Any:
    if func not in (_rebuild_tensor, _rebuild_parameter):
        raise UnsafePickleError(f"refusing tensor rebuild through {func!r}")
    return func(*args)


def _torch_globals() -> dict[tuple[str, str], Any]:
    allowed: dict[tuple[str, str], Any] = {
        ("torch._utils", "_rebuild_tensor_v2"): _rebuild_tensor,
        ("torch._utils", "_rebuild_parameter"): _rebuild_parameter,
        ("torch._utils", "_rebuild_parameter_with_state"): _rebuild_parameter,
        ("torch._tensor", "_rebuild_from_type_v2"): _rebuild_from_type,
        ("torch", "Size"): torch.Size,
        ("torch", "device"): lambda *args: "cpu",  # storage locations are ignored: all loads go to CPU
    }
    for name, dtype in _STORAGE_DTYPES.items():
        allowed[("torch", name)] = _StorageType(dtype)
    for name in ("float32", "float64", "float16", "bfloat16", "int64", "int32", "uint8", "bool"):
        allowed[("torch", name)] = getattr(torch, name)
    return allowed


def _read_torch_zip(path: Path) -> Any:
    """Unpickle a torch zip checkpoint with the restricted unpickler; storages become flat CPU tensors."""
    try:
        archive = zipfile.ZipFile(path)
    except zipfile.BadZipFile as exc:
        raise CheckpointError(
            f"{path}: not a torch zip checkpoint (legacy pre-1.6 torch files and plain pickles are not read; "
            "re-save it with a recent torch)"
        ) from exc
    with archive:
        names = archive.namelist()
        pickles = [n for n in names if n.endswith("/data.pkl") or n == "data.pkl"]
        if not pickles:
            raise CheckpointError(f"{path}: zip archive without data.pkl, not a torch checkpoint")
        root = pickles[0][: -len("data.pkl")]
        byteorder = f"{root}byteorder"
        if byteorder in names and archive.read(byteorder).decode().strip() != sys.byteorder:
            raise CheckpointError(f"{path}: stored in {archive.read(byteorder).decode()}-endian order")
        storages: dict[str, torch.Tensor] = {}

        def persistent_load(pid: Any) -> torch.Tensor:
            if not (isinstance(pid, tuple) and pid and pid[0] == "storage"):
                raise UnsafePickleError(f"{path}: unsupported persistent id {pid!r}")
            storage_type, key = pid[1], str(pid[2])
            dtype = storage_type.dtype if isinstance(storage_type, _StorageType) else torch.uint8
            if key not in storages:
                raw = bytearray(archive.read(f"{root}data/{key}"))
                storages[key] = torch.frombuffer(raw, dtype=dtype) if raw else torch.empty(0, dtype=dtype)
            return storages[key]

        with archive.open(pickles[0]) as handle:
            unpickler = RestrictedUnpickler(
                handle,
                extra_globals=_torch_globals(),
                stub_prefixes=OFFICIAL_STUB_PREFIXES,
                persistent_load=persistent_load,
            )
            try:
                return unpickler.load()
            except UnsafePickleError as exc:
                raise UnsafePickleError(f"{path}: {exc}") from None


def _module_state_dict(module: StubObject, prefix: str = "") -> "OrderedDict[str, torch.Tensor]":
    """Walk a stubbed nn.Module's ``_parameters`` / ``_buffers`` / ``_modules`` as ``nn.Module.state_dict``."""
    out: OrderedDict[str, torch.Tensor] = OrderedDict()
    state = module.__dict__
    non_persistent = state.get("_non_persistent_buffers_set", set())
    for name, value in (state.get("_parameters") or {}).items():
        if value is not None:
            out[prefix + name] = value
    for name, value in (state.get("_buffers") or {}).items():
        if value is not None and name not in non_persistent:
            out[prefix + name] = value
    for name, child in (state.get("_modules") or {}).items():
        if child is not None:
            out.update(_module_state_dict(child, f"{prefix}{name}."))
    return out


def _strip_prefix(state_dict: Mapping[str, torch.Tensor], prefix: str) -> "OrderedDict[str, torch.Tensor]":
    if state_dict and all(key.startswith(prefix) for key in state_dict):
        return OrderedDict((key[len(prefix) :], value) for key, value in state_dict.items())
    return OrderedDict(state_dict)


def load_official_checkpoint(path: str | os.PathLike) -> "OrderedDict[str, torch.Tensor]":
    """Read an official ViNT / NoMaD checkpoint into a state_dict, safely (nothing in the file is executed).

    Accepts the trainer / release format (``{"model": <nn.Module>, ...}``, DataParallel-wrapped or not),
    a dict with a ``"state_dict"`` or ``"model"`` state_dict, and bare state_dicts.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint file not found: {path}")
    obj = _read_torch_zip(path)
    if isinstance(obj, dict) and "model" in obj:
        obj = obj["model"]
    elif isinstance(obj, dict) and "state_dict" in obj:
        obj = obj["state_dict"]
    if isinstance(obj, StubObject):
        state_dict = _module_state_dict(obj)
    elif isinstance(obj, Mapping) and all(isinstance(v, torch.Tensor) for v in obj.values()):
        state_dict = OrderedDict(obj)
    else:
        raise CheckpointError(f"{path}: neither a pickled model nor a state_dict (found {type(obj).__name__})")
    if not state_dict:
        raise CheckpointError(f"{path}: the checkpoint holds no tensors")
    return _strip_prefix(state_dict, "module.")


def load_state_dict_checked(
    model: nn.Module, state_dict: Mapping[str, torch.Tensor], source: str = "checkpoint", strict: bool = True
) -> tuple[list[str], list[str]]:
    """Load ``state_dict`` into ``model``; shape mismatches always fail, naming key, expected and found shapes.

    With ``strict`` missing or unexpected keys fail too (listing them); otherwise they are returned as
    ``(missing, unexpected)`` for the caller to report.
    """
    own = model.state_dict()
    mismatched = [
        f"{key}: model expects {tuple(own[key].shape)}, {source} has {tuple(value.shape)}"
        for key, value in state_dict.items()
        if key in own and tuple(own[key].shape) != tuple(value.shape)
    ]
    if mismatched:
        raise CheckpointError(f"{source}: shape mismatch for {len(mismatched)} key(s):\n  " + "\n  ".join(mismatched))
    missing = [key for key in own if key not in state_dict]
    unexpected = [key for key in state_dict if key not in own]
    if strict and (missing or unexpected):
        raise CheckpointError(
            f"{source}: {len(missing)} missing key(s) {_preview(missing)} and "
            f"{len(unexpected)} unexpected key(s) {_preview(unexpected)}"
        )
    model.load_state_dict(state_dict, strict=False)
    return missing, unexpected


def _preview(keys: list[str], limit: int = 8) -> str:
    shown = ", ".join(keys[:limit])
    return f"[{shown}{', ...' if len(keys) > limit else ''}]"


def save_checkpoint(path: str | os.PathLike, state_dict: Mapping[str, torch.Tensor], **meta: Any) -> Path:
    """Write a weights-only vint_adapt checkpoint atomically. ``meta`` must be plain data (str, numbers,
    lists, dicts): e.g. ``model_config``, ``goal_encoder`` ({"name", "kwargs"}), ``base_checkpoint``."""
    from vint_adapt.atomic import atomic_write

    path = Path(path)
    payload = {"format": FORMAT_TAG, **meta, "state_dict": {k: v.detach().cpu() for k, v in state_dict.items()}}
    with atomic_write(path) as handle:
        torch.save(payload, handle)
    return path


def average_checkpoints(out: str | os.PathLike, paths: list[str | os.PathLike]) -> Path:
    """Write the mean of vint_adapt checkpoints' floating-point weights (a weight "soup"; BatchNorm statistics
    averaged too) to ``out``, with the first file's metadata and its other tensors (e.g. BN step counters)."""
    models = [load_checkpoint(path) for path in paths]
    if not models:
        raise CheckpointError("average_checkpoints needs at least one checkpoint")
    first = models[0]["state_dict"]
    for path, model in zip(paths[1:], models[1:]):
        if set(model["state_dict"]) != set(first):
            raise CheckpointError(f"{path}: its weights' names differ from {paths[0]}'s; only the same model averages")
    mean = {k: (sum(m["state_dict"][k].float() for m in models) / len(models)).to(v.dtype) if v.is_floating_point()
            else v for k, v in first.items()}
    return save_checkpoint(out, mean, **{k: v for k, v in models[0].items() if k not in ("format", "state_dict")})


def load_checkpoint(path: str | os.PathLike) -> dict[str, Any]:
    """Read a vint_adapt checkpoint (weights-only load; nothing executed). Returns the whole payload."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint file not found: {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises UnpicklingError / RuntimeError variants
        raise CheckpointError(
            f"{path}: not a weights-only vint_adapt checkpoint ({type(exc).__name__}: {str(exc)[:200]}); "
            "official ViNT files are read with load_official_checkpoint / ViNT.from_official"
        ) from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT_TAG:
        raise CheckpointError(f"{path}: missing format tag '{FORMAT_TAG}'; not a vint_adapt checkpoint")
    return payload

