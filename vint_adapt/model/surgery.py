"""Model surgery, one mechanism: switch a module instance's class in place.

Both the fast kernels (:mod:`vint_adapt.model.fast`) and LoRA (:mod:`vint_adapt.lora`) change *how* a module
computes by giving the existing instance a class that holds exactly the same state (a subclass that overrides
``forward``, or a sibling with the same parameters and buffers). Parameters, buffers, their identities, the
``state_dict`` keys and their order are untouched, so checkpoints, optimizers and peft see the same plain
modules whichever swaps were made, and a swap is undone by swapping back.
"""

from __future__ import annotations

from typing import Mapping

from torch import nn


def swap_class(module: nn.Module, cls: type) -> nn.Module:
    """Give ``module`` the class ``cls`` in place (``cls`` must hold the same state as the current class)."""
    module.__class__ = cls
    return module


def swap_classes(model: nn.Module, mapping: Mapping[type, type]) -> list[nn.Module]:
    """Swap every submodule of ``model`` whose *exact* type is a key of ``mapping`` to its value; returns them.

    Exact types only, so a module already swapped (a subclass) is left alone and a second call changes nothing.
    """
    swapped = [module for module in model.modules() if type(module) in mapping]
    for module in swapped:
        swap_class(module, mapping[type(module)])
    return swapped
