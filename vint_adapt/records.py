"""One flat record per run: what it was (its whole resolved configuration) and what it measured.

Every training or evaluation job writes ``record.json`` into its folder when it finishes:

- ``config.<section>.<key>``: the resolved configuration, flattened (``config.task.label``, ``config.data.hours``,
  ``config.optim.lr``, ``config.env.name`` ...), so a new setting appears in every later record by itself;
- ``train.<key>``: the training summary (steps, seconds, data used, final metrics under ``train.metrics.``);
- ``eval.<key>``: the closed-loop evaluation's scalar figures (success, in-lane, the lane statistics ...);
- ``model.<key>``: for an evaluation of a trained model, that model's own training record (so a
  re-evaluation knows which method it measures without guessing);
- ``run.dir``, ``run.kind``, ``run.record_version``.

:func:`read_records` gathers them into one pandas DataFrame (a row per run). The method a row belongs to is
what its recipe declared (``config.task.family`` / ``config.task.label``), never inferred from other settings.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Iterable, Mapping

RECORD_FILE = "record.json"
RECORD_VERSION = 1


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}`` (lists and scalars are leaves), as ``pandas.json_normalize``."""
    import pandas as pd

    flat = pd.json_normalize(dict(tree), sep=".").iloc[0].to_dict() if tree else {}
    return {f"{prefix}{key}": _plain(value) for key, value in flat.items()}


def _plain(value: Any) -> Any:
    """numpy scalars from pandas back to Python ones (JSON-writable)."""
    return value.item() if hasattr(value, "item") and not isinstance(value, (list, dict, str)) else value


def make_record(config: Mapping[str, Any], summary: Mapping[str, Any], run_dir: str | Path) -> dict[str, Any]:
    """The flat record of a finished job: ``config`` (resolved, plain containers) and its ``summary``."""
    kind = config.get("task", {}).get("kind")
    evaluation = dict(summary.get("evaluation") or {})
    record: dict[str, Any] = {"run.record_version": RECORD_VERSION, "run.dir": portable_path(str(Path(run_dir).resolve())),
                              "run.kind": kind}
    record.update(flatten(config, "config."))
    if kind == "train":
        record.update(flatten({key: value for key, value in summary.items() if key != "evaluation"}, "train."))
    record.update(flatten({k: v for k, v in evaluation.items() if not isinstance(v, (dict, list))}, "eval."))
    model = _training_record_of(evaluation.get("checkpoint")) if kind == "evaluate" else None
    if model is not None:
        record.update({f"model.{key}": value for key, value in model.items()})
    return record


def write_record(run_dir: str | Path, config: Mapping[str, Any], summary: Mapping[str, Any]) -> Path:
    """Write ``<run_dir>/record.json`` atomically (see :func:`make_record`)."""
    from vint_adapt.atomic import write_json

    return write_json(Path(run_dir) / RECORD_FILE, make_record(config, summary, run_dir))


def read_record(run_dir: str | Path) -> dict[str, Any] | None:
    """The record of ``run_dir``, or None when it has none (a run made before records existed, or unfinished)."""
    path = Path(run_dir) / RECORD_FILE
    if not path.is_file():
        return None
    record = json.loads(path.read_text())
    if not isinstance(record, dict) or record.get("run.record_version") != RECORD_VERSION:
        raise ValueError(f"{path}: not a version-{RECORD_VERSION} run record")
    return record


def _training_record_of(checkpoint: Any) -> dict[str, Any] | None:
    """The record of the training run that wrote ``checkpoint`` (its folder or its model.pt), if it has one."""
    if not checkpoint:
        return None
    path = Path(str(checkpoint))
    record = read_record(path if path.is_dir() else path.parent)
    return record if record is not None and record.get("run.kind") == "train" else None


def read_records(roots: Iterable[str | Path]):
    """Every ``record.json`` under ``roots`` as a pandas DataFrame, a row per run (columns as in the records)."""
    import pandas as pd

    rows = [read_record(path.parent) for root in roots for path in sorted(Path(root).rglob(RECORD_FILE))]
    return pd.DataFrame([row for row in rows if row is not None])


def portable_path(value: Any) -> Any:
    """An absolute path inside the working directory as a relative one, so a written table names no machine."""
    if not value or not os.path.isabs(str(value)):
        return value
    relative = os.path.relpath(str(value))
    return value if relative.startswith("..") else relative
