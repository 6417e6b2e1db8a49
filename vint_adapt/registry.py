"""Name registries for goal-modality adapters, task specs and exploration's subgoal proposers.

Built-ins register themselves when :mod:`vint_adapt.adapters` / :mod:`vint_adapt.tasks` /
:mod:`vint_adapt.navigation.explore` are imported. Third-party packages add names through entry points (groups
``vint_adapt.adapters``, ``vint_adapt.tasks`` and ``vint_adapt.proposers``), e.g. in a plugin's
``pyproject.toml``::

    [project.entry-points."vint_adapt.adapters"]
    depth = "my_plugin.depth:build"

Both are looked up lazily on first use; an entry point is imported only when its name is requested.
"""

from __future__ import annotations

import importlib
import importlib.metadata
from typing import Any, Callable, TypeVar

T = TypeVar("T")

ADAPTER_GROUP = "vint_adapt.adapters"
TASK_GROUP = "vint_adapt.tasks"
PROPOSER_GROUP = "vint_adapt.proposers"


class UnknownNameError(KeyError, ValueError):
    """An unregistered adapter or task name; the message lists the registered names."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class Registry:
    """Maps names to factories, from explicit registration, a built-in package and entry points."""

    def __init__(self, kind: str, group: str, builtin_package: str) -> None:
        self.kind = kind
        self.group = group
        self.builtin_package = builtin_package
        self._entries: dict[str, Any] = {}
        self._entry_points: dict[str, importlib.metadata.EntryPoint] = {}
        self._discovered = False

    def register(self, name: str) -> Callable[[T], T]:
        """Decorator registering a factory (class or builder function) under ``name``."""

        def decorator(obj: T) -> T:
            current = self._entries.get(name)
            if current is not None and current is not obj:
                raise ValueError(f"{self.kind} {name!r} is already registered to {current!r}")
            self._entries[name] = obj
            return obj

        return decorator

    def _discover(self) -> None:
        if self._discovered:
            return
        importlib.import_module(self.builtin_package)
        self._discovered = True
        for ep in importlib.metadata.entry_points(group=self.group):
            # Explicit registrations win over a plugin that reuses a built-in name.
            if ep.name not in self._entries:
                self._entry_points.setdefault(ep.name, ep)

    def get(self, name: str) -> Any:
        """The factory registered under ``name`` (loading its entry point if needed)."""
        self._discover()
        if name in self._entries:
            return self._entries[name]
        ep = self._entry_points.get(name)
        if ep is None:
            raise UnknownNameError(
                f"unknown {self.kind} {name!r}; registered {self.kind}s: {', '.join(self.available())}"
            )
        obj = ep.load()
        self._entries[name] = obj
        return obj

    def available(self) -> list[str]:
        """Sorted names known so far: registered plus discovered (not yet loaded) entry points."""
        self._discover()
        return sorted(set(self._entries) | set(self._entry_points))

    def reset_discovery(self) -> None:
        """Forget discovered entry points so the next lookup scans them again (tests, late installs)."""
        for name in list(self._entry_points):
            self._entries.pop(name, None)
        self._entry_points.clear()
        self._discovered = False


ADAPTERS = Registry("adapter", ADAPTER_GROUP, "vint_adapt.adapters")
TASKS = Registry("task", TASK_GROUP, "vint_adapt.tasks")
PROPOSERS = Registry("subgoal proposer", PROPOSER_GROUP, "vint_adapt.navigation.explore")


def register_adapter(name: str) -> Callable[[T], T]:
    """Register an adapter builder ``build(token_dim: int, **kwargs) -> nn.Module`` under ``name``."""
    return ADAPTERS.register(name)


def register_task(name: str) -> Callable[[T], T]:
    """Register a :class:`~vint_adapt.tasks.base.TaskSpec` subclass (or factory) under ``name``."""
    return TASKS.register(name)


def register_proposer(name: str) -> Callable[[T], T]:
    """Register a subgoal proposer builder ``build(bank: TopoMap | None, settings) -> SubgoalProposer`` (``bank``:
    the ``topomap=`` folder's map when given; ``settings``: the ``explore`` config) under ``name``."""
    return PROPOSERS.register(name)


def get_adapter(name: str) -> Callable[..., Any]:
    """The adapter builder registered as ``name``; raises :class:`UnknownNameError` listing choices."""
    return ADAPTERS.get(name)


def get_task(name: str) -> Callable[..., Any]:
    """The task-spec factory registered as ``name``; raises :class:`UnknownNameError` listing choices."""
    return TASKS.get(name)


def make_task(name: str, options: dict[str, Any] | None = None) -> Any:
    """The task spec registered as ``name``, built with ``options`` (``task.goal_options``, or those a model
    file saved); options the spec does not take are refused with a ValueError naming them and the goal."""
    options = dict(options or {})
    try:
        return get_task(name)(**options)
    except TypeError as err:
        raise ValueError(f"task.goal_options {options} do not fit the '{name}' goal: {err}") from None


def available_adapters() -> list[str]:
    """Names of all known adapters, built-in and from entry points."""
    return ADAPTERS.available()


def available_tasks() -> list[str]:
    """Names of all known task specs, built-in and from entry points."""
    return TASKS.available()
