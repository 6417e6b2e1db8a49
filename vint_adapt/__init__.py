"""vint_adapt: fine-tune and goal-adapt the ViNT visual-navigation foundation model."""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# Public names, imported lazily so `python -m vint_adapt --help` and the checkpoint reader stay light.
_EXPORTS = {
    "ViNT": "vint_adapt.model.vint",
    "ViNTConfig": "vint_adapt.model.config",
    "load_official_checkpoint": "vint_adapt.checkpoint",
    "CheckpointError": "vint_adapt.checkpoint",
}
__all__ = list(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'vint_adapt' has no attribute '{name}'")
