"""Build a ViNT for a run: architecture, starting weights, goal adapter, frozen parts; save / load it."""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any, Iterable, Mapping

import torch
from torch import nn

from vint_adapt.checkpoint import (
    CheckpointError,
    load_checkpoint,
    load_official_checkpoint,
    load_state_dict_checked,
    save_checkpoint,
)
from vint_adapt.model.config import FREEZE_GROUPS
from vint_adapt.model.gnm import GNM, GNMConfig
from vint_adapt.model.vint import GOAL_ADAPTER_MODULES, ViNT, ViNTConfig
from vint_adapt.registry import get_adapter

ARCH_KEYS = tuple(ViNTConfig.__dataclass_fields__)
GNM_KEYS = tuple(key for key in GNMConfig.__dataclass_fields__ if key != "arch")


def architecture(backbone_cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The model's constructor arguments out of a ``backbone`` config node: ViNT's, or with ``arch: gnm``
    GNM's (the key is only there for GNM, so ViNT files and records made before it keep matching)."""
    if backbone_cfg.get("arch", "vint") == "gnm":
        return {"arch": "gnm", **{key: backbone_cfg[key] for key in GNM_KEYS}}
    return {key: backbone_cfg[key] for key in ARCH_KEYS}


def build_goal_encoder(name: str, kwargs: Mapping[str, Any], model: nn.Module | ViNTConfig | GNMConfig) -> nn.Module:
    """Build registered goal adapter ``name`` for a model (a ViNT or GNM, or its config).

    Every builder is called alike: of the model's token size (``token_dim``), observation encoder
    (``encoder``), fusion (``late_fusion``), architecture (``arch``) and context (``context_size``) it gets
    those its signature names, plus ``kwargs``.
    """
    builder = get_adapter(name)
    config = getattr(model, "config", model)
    context = {"token_dim": config.obs_encoding_size, "encoder": getattr(config, "obs_encoder", None),
               "late_fusion": getattr(config, "late_fusion", False), "arch": getattr(config, "arch", "vint"),
               "context_size": config.context_size}
    accepted = inspect.signature(builder).parameters
    return builder(**{k: v for k, v in context.items() if k in accepted and k not in kwargs}, **kwargs)


GOAL_PREFIXES = tuple(f"{name}." for name in GOAL_ADAPTER_MODULES)
# the goal adapter of official ViNT files (the original early-fusion image encoder), and of model files that
# record none
OFFICIAL_GOAL_ADAPTER = "image"


def read_weights(path: str | Path) -> tuple[Mapping[str, Any], str, Mapping[str, Any] | None]:
    """A weights file's state_dict, the registered name of the goal adapter it holds (a model file's record;
    official files hold the original image encoder) and the architecture it records (None for official files)."""
    try:
        payload = load_checkpoint(path)
    except CheckpointError:
        return load_official_checkpoint(path), OFFICIAL_GOAL_ADAPTER, None
    held = (payload.get("goal_encoder") or {}).get("name") or OFFICIAL_GOAL_ADAPTER
    return payload["state_dict"], held, payload.get("model_config")


def check_same_architecture(path: str | Path, recorded: Mapping[str, Any] | None, model: nn.Module) -> None:
    """Fail, naming the settings, when the file ``path`` records (``recorded``) another architecture than
    ``model``'s; official files record none and are checked key by key on loading."""
    if not recorded:
        return
    recorded, own = {"arch": "vint", **recorded}, {"arch": "vint", **model.config_dict()}
    differ = [f"backbone.{key}={recorded[key]}" for key in sorted(set(recorded) & set(own))
              if recorded[key] != own[key]]
    if differ:
        raise CheckpointError(f"{path} holds a model of another architecture than this run's; to adapt it, set "
                              f"{' '.join(differ)}")


def build_vint(config: Mapping[str, Any], goal_encoder: Mapping[str, Any]) -> ViNT | GNM:
    """A model with constructor arguments ``config`` (a ViNT's, or a GNM's with ``arch: gnm``) and the goal
    adapter ``{"name", "kwargs"}`` built in."""
    kwargs = goal_encoder.get("kwargs") or {}
    if config.get("arch", "vint") == "gnm":
        gnm = GNMConfig(**config)
        return GNM(**{key: config[key] for key in GNM_KEYS},
                   goal_encoder=build_goal_encoder(goal_encoder["name"], kwargs, gnm))
    arch = ViNTConfig(**config)
    return ViNT(**config, goal_encoder=build_goal_encoder(goal_encoder["name"], kwargs, arch))


def load_weights(model: ViNT | GNM, path: str | Path, strict: bool = False,
                 goal_adapter: str | None = None) -> tuple[list[str], list[str], bool]:
    """Load an official ViNT file or a vint_adapt model file into ``model`` (shape mismatches fail).

    ``goal_adapter`` (the model's adapter name): the file's goal adapter weights load only when the file holds
    the same adapter; otherwise they are ignored and the model's fresh adapter keys are not reported missing.
    A model file that records another architecture fails, naming the ``backbone.*`` settings it needs.
    Returns ``(missing, unexpected, goal_loaded)``.
    """
    state_dict, held, recorded = read_weights(path)
    check_same_architecture(path, recorded, model)
    goal_loaded = goal_adapter is None or held == goal_adapter
    if not goal_loaded:
        state_dict = {k: v for k, v in state_dict.items() if not k.startswith(GOAL_PREFIXES)}
    missing, unexpected = load_state_dict_checked(model, state_dict, source=str(path), strict=strict)
    if not goal_loaded:  # the fresh adapter's keys are missing from the file by design
        missing = [key for key in missing if not key.startswith(GOAL_PREFIXES)]
    return missing, unexpected, goal_loaded




def freeze(model: nn.Module, groups: Iterable[str]) -> list[str]:
    """Set ``requires_grad=False`` on the named groups (see ``FREEZE_GROUPS``); returns frozen prefixes."""
    prefixes: list[str] = []
    for group in groups:
        if group not in FREEZE_GROUPS:
            raise ValueError(f"unknown freeze group '{group}'; choose from {', '.join(FREEZE_GROUPS)}")
        prefixes.extend(FREEZE_GROUPS[group])
    for name, param in model.named_parameters():
        if name.startswith(tuple(prefixes)):
            param.requires_grad_(False)
    return prefixes


def count_parameters(model: nn.Module) -> tuple[int, int]:
    """(trainable, total) parameter counts, excluding the never-run ``decoder.sa_layer`` template."""
    trainable = total = 0
    for name, param in model.named_parameters():
        if ".sa_layer." in f".{name}":
            continue
        total += param.numel()
        trainable += param.numel() if param.requires_grad else 0
    return trainable, total


def save_model(path: str | Path, model: ViNT, goal_encoder: Mapping[str, Any], **meta: Any) -> Path:
    """Write the full (merged) model as a weights-only vint_adapt checkpoint with what rebuilds it."""
    return save_checkpoint(
        path, model.state_dict(), model_config=model.config_dict(), goal_encoder=dict(goal_encoder), **meta
    )


def save_trained_parts(path: str | Path, model: ViNT, goal_encoder: Mapping[str, Any], base: str, **meta: Any) -> Path:
    """Write only the parameters that trained (adapter and unfrozen parts) and the BN statistics, plus a
    reference to the base."""
    trained = {name for name, p in model.named_parameters() if p.requires_grad}
    modules_trained = {name.rsplit(".", 1)[0] for name in trained}
    state = {
        key: value
        for key, value in model.state_dict().items()
        if key in trained or (key.rsplit(".", 1)[0] in modules_trained and not key.endswith("num_batches_tracked"))
        # every BN's statistics: a frozen encoder's may have been re-estimated (optim.recalibrate_frozen_bn)
        or key.endswith(("running_mean", "running_var"))
    }
    return save_checkpoint(
        path, state, model_config=model.config_dict(), goal_encoder=dict(goal_encoder), base_checkpoint=base,
        partial=True, **meta,
    )


def load_model(path: str | Path) -> ViNT:
    """Rebuild a model from a vint_adapt model file (full, or partial on top of its referenced base)."""
    payload = load_checkpoint(path)
    spec = payload.get("goal_encoder") or {"name": OFFICIAL_GOAL_ADAPTER, "kwargs": {}}
    model = build_vint(payload["model_config"], spec)
    if payload.get("partial"):
        base = payload.get("base_checkpoint")
        if not base:
            raise CheckpointError(f"{path}: a partial checkpoint without base_checkpoint")
        load_weights(model, base, strict=False, goal_adapter=spec["name"])
        load_state_dict_checked(model, payload["state_dict"], source=str(path), strict=False)
    else:
        load_state_dict_checked(model, payload["state_dict"], source=str(path), strict=True)
    return model.eval()

