"""Closed-loop evaluation of ViNT policies in the highway-env towns.

* :mod:`~vint_adapt.evaluation.runner` — episodes, policies (model / oracle / straight), :func:`evaluate`,
  :func:`evaluate_from_config` (the ``task=evaluate`` entry) and the summary schema.
* :mod:`~vint_adapt.evaluation.settings` — :class:`EvalConfig`, the ``eval`` settings (schema and runner argument).
* :mod:`~vint_adapt.evaluation.controller` — pure pursuit on predicted waypoints + cruise-speed control.
* :mod:`~vint_adapt.evaluation.goals` — goals at evaluation time through ``TaskSpec.eval_goal``.
* :mod:`~vint_adapt.evaluation.metrics` — per-episode results and torchmetrics aggregation.
* :mod:`~vint_adapt.evaluation.pictures` — rollout map and egocentric frame strip.

Submodules are imported lazily (the runner pulls in highway-env and torch).
"""

from __future__ import annotations

from typing import Any

__all__ = ["evaluate", "evaluate_from_config", "EvalConfig", "SUMMARY_KEYS"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from vint_adapt.evaluation import runner

        return getattr(runner, name)
    raise AttributeError(f"module 'vint_adapt.evaluation' has no attribute {name!r}")
