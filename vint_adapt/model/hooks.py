"""Measuring a model on data through forward hooks (the start-up measurements of :mod:`.dormant` and
:mod:`.goal_token`)."""

from __future__ import annotations

from typing import Any, Callable, Iterable

from torch import nn


def unwrapped(model: nn.Module) -> nn.Module:
    """The ViNT / GNM inside a peft wrapper (or the model itself)."""
    return model.get_base_model() if hasattr(model, "get_base_model") else model


def run_hooked(model: nn.Module, batches: Iterable[Any], forward: Callable[[Any], Any],
               hooks: list[tuple[nn.Module, Callable[..., None]]]) -> None:
    """Run ``forward(batch)`` over ``batches`` in eval mode (no dropout) with each ``(module, hook)`` attached as
    a forward hook; the hooks are removed and every module's mode restored afterwards, also on an error."""
    handles = [module.register_forward_hook(hook) for module, hook in hooks]
    modes = {m: m.training for m in model.modules()}
    try:
        model.eval()
        for batch in batches:
            forward(batch)
    finally:
        for handle in handles:
            handle.remove()
        for module, mode in modes.items():
            module.training = mode
