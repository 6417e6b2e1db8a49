"""The shipped foundation backbone: where it lives, what made it, and when a run starts from it.

The repository holds one pretrained ViNT (``vint_adapt/weights/``): fp16 weights in the project's weights-only
checkpoint format, with a JSON record of its sha256, the command that made it and its training figures. A
``task.init=pretrained`` run with no ``backbone.checkpoint`` starts from it whenever the run's architecture is
the backbone's; any other architecture falls back to the (cached) ``pretrain`` recipe.

Export a trained backbone (its ``model.pt``) to the shipped form::

    python -m vint_adapt.backbones export outputs/pretrain/model.pt --command "python -m vint_adapt task=pretrain"
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path
from typing import Any, Mapping

import torch

from vint_adapt.atomic import write_json
from vint_adapt.checkpoint import load_checkpoint, save_checkpoint

WEIGHTS_DIR = Path(__file__).resolve().parent / "weights"
SHIPPED_NAME = "vint_source240"
MAX_SHIPPED_BYTES = 64 * 10**6  # the repository's limit for its one large binary


def shipped_paths(name: str | None = None, directory: Path | None = None) -> tuple[Path, Path]:
    """(weights file, JSON record) of shipped backbone ``name`` (default :data:`SHIPPED_NAME`), in
    :data:`WEIGHTS_DIR` unless ``directory``."""
    name = name or SHIPPED_NAME
    directory = Path(directory) if directory is not None else WEIGHTS_DIR
    return directory / f"{name}.pt", directory / f"{name}.json"


def sha256_of(path: Path) -> str:
    """Hex sha256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def read_record(name: str | None = None, directory: Path | None = None) -> dict[str, Any] | None:
    """The shipped backbone's JSON record, or None when none is shipped."""
    weights, record = shipped_paths(name, directory)
    if not (weights.is_file() and record.is_file()):
        return None
    return json.loads(record.read_text())


def shipped_backbone(arch: Mapping[str, Any], name: str | None = None, directory: Path | None = None) -> Path | None:
    """The shipped weights file when one is shipped and its architecture is ``arch``; else None.

    The file's sha256 must match its record: a damaged or replaced file fails here with both hashes.
    """
    record = read_record(name, directory)
    if record is None or dict(record["model_config"]) != dict(arch):
        return None
    weights, _ = shipped_paths(name, directory)
    actual = sha256_of(weights)
    if actual != record["sha256"]:
        raise ValueError(f"shipped backbone {weights}: sha256 {actual} does not match its record {record['sha256']} "
                         "(a damaged checkout or a Git LFS pointer?); restore the file or set backbone.checkpoint")
    return weights


def export_backbone(model_path: str | Path, name: str | None = None, directory: Path | None = None,
                    **info: Any) -> Path:
    """Write ``model_path``'s weights in fp16 as the shipped backbone ``name``, with its JSON record.

    ``info`` (plain data: the command that made it, its steps, hours, validation figures) goes into the record.
    Fails when the result is over :data:`MAX_SHIPPED_BYTES`.
    """
    payload = load_checkpoint(model_path)
    state = {k: v.half() if v.is_floating_point() else v for k, v in payload["state_dict"].items()}
    meta = {k: v for k, v in payload.items() if k not in ("format", "state_dict")}
    weights, record = shipped_paths(name, directory)
    save_checkpoint(weights, state, **meta)
    size = weights.stat().st_size
    if size > MAX_SHIPPED_BYTES:
        weights.unlink()
        raise ValueError(f"{weights}: {size / 1e6:.1f} MB is over the {MAX_SHIPPED_BYTES / 1e6:.0f} MB limit")
    entry = {"file": weights.name, "sha256": sha256_of(weights), "bytes": size, "dtype": "float16",
             "model_config": meta.get("model_config"), "camera": meta.get("camera"), **info}
    write_json(record, entry)
    return weights


def main(argv: list[str] | None = None) -> None:
    """``python -m vint_adapt.backbones export <model.pt> [--command ...] [--info key=value ...]``."""
    parser = argparse.ArgumentParser(description="Export a trained backbone as the shipped fp16 weights.")
    sub = parser.add_subparsers(dest="action", required=True)
    export = sub.add_parser("export")
    export.add_argument("model", help="a vint_adapt model.pt (the pretrain run's)")
    export.add_argument("--name", default=SHIPPED_NAME)
    export.add_argument("--command", default=None, help="the command that trained it (kept in the record)")
    export.add_argument("--info", nargs="*", default=[], help="key=value pairs (JSON values allowed)")
    args = parser.parse_args(argv)
    info: dict[str, Any] = {"command": args.command}
    for item in args.info:
        key, _, value = item.partition("=")
        try:
            info[key] = json.loads(value)
        except json.JSONDecodeError:
            info[key] = value
    path = export_backbone(args.model, args.name, **info)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB, sha256 {sha256_of(path)})")


if __name__ == "__main__":
    torch.set_num_threads(1)
    main()
