"""What "frozen" means, in one place: no gradient, and the frozen part runs in eval mode.

A frozen submodule (all its parameters have ``requires_grad=False``) always runs as at inference: BatchNorm
uses, and never updates, its running statistics; dropout and drop-connect are off. That holds for the
pooled-feature dropout of a frozen EfficientNet too, so a frozen observation encoder is a pure function of
the frame, which is what lets :mod:`vint_adapt.model.feature_cache` compute its features once per frame.
Training code switches modes with :func:`set_train_mode` (the Lightning module does, every batch).
"""

from __future__ import annotations

from torch import nn


def frozen_submodules(model: nn.Module) -> list[nn.Module]:
    """Submodules of ``model`` that have parameters and none of them trainable."""
    return [module for module in model.modules() if is_frozen(module)]


def set_train_mode(model: nn.Module, mode: bool = True, frozen: list[nn.Module] | None = None) -> nn.Module:
    """``model.train(mode)``, keeping the frozen submodules (``frozen``, default: found now) in eval mode."""
    model.train(mode)
    if mode:
        for module in frozen if frozen is not None else frozen_submodules(model):
            module.eval()
    return model


def freeze_obs_encoder(model: nn.Module) -> nn.Module:
    """Freeze ``model.obs_encoder`` (no gradient; eval mode from :func:`set_train_mode`); returns ``model``."""
    model.obs_encoder.requires_grad_(False)
    model.obs_encoder.eval()
    return model


def is_frozen(module: nn.Module) -> bool:
    """Whether ``module`` has parameters and none of them trainable."""
    params = list(module.parameters())
    return bool(params) and not any(p.requires_grad for p in params)
