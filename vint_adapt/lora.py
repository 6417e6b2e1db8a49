"""Parameter-efficient fine-tuning of the ViNT backbone with peft LoRA (issue 8).

Typical use::

    model = ViNT.from_official("vint.pth")                  # or any ViNT
    model = apply_lora(model, **asdict(LoraSettings()))     # in place; returns a peft ``PeftModel``
    ... train: only the LoRA tensors require grad ...
    save_lora(model, "run/adapter.pt", base_checkpoint="vint.pth")
    model = load_lora(ViNT.from_official("vint.pth"), "run/adapter.pt")   # the same outputs, bit for bit
    plain = merge_lora(model)                               # a plain ViNT, official keys, no peft

What is adapted (``targets``: group names from :data:`TARGET_GROUPS`, or regexes matched with
``re.fullmatch`` against the ViNT's module names):

* ``attention``: every ``decoder.sa_decoder.layers.N.self_attn`` (``nn.MultiheadAttention``). peft (>= 0.22)
  puts LoRA on the packed ``in_proj_weight`` *and* on ``out_proj``, and merges them for each forward call,
  because ``nn.MultiheadAttention`` never calls ``out_proj.forward``. Targeting ``out_proj`` on its own
  would wrap a module that is never called and train nothing, so any target that names or matches an
  ``out_proj`` is refused with an error.
* ``feedforward``: ``linear1`` / ``linear2`` of every encoder layer.
* ``compress``: ``compress_obs_enc`` / ``compress_goal_enc`` (skipped where they are ``nn.Identity``).
* ``mlp``: ``decoder.output_layers.0..4``.
* ``predictors`` (not default): ``dist_predictor.0`` / ``action_predictor.0``.
* ``conv`` (``conv=True``): the dense (groups == 1) convolutions of both EfficientNets: the stem, the head,
  and each block's expand, squeeze-excite and project convs. Depthwise convs are never adapted (peft needs
  the rank to be a multiple of ``groups`` and cannot merge grouped convs).

``decoder.sa_layer`` is the official code's unused template layer: it is never a candidate, so no target
can put an adapter on it.

Four traps this module handles:

1. **Eval-mode fast path.** In eval mode (no grad) ``nn.TransformerEncoderLayer.forward`` calls the fused
   ``torch._transformer_encoder_layer_fwd`` with the raw ``in_proj_weight`` / ``linear1.weight`` / ... tensors,
   bypassing the LoRA wrappers: an adapted model would silently evaluate as the base model. Every encoder
   layer that holds an adapter gets ``activation_relu_or_gelu = 0``, one of the conditions torch checks
   before taking the fast path (it only selects the fused kernel's activation; the regular path calls
   ``layer.activation``). The flag is per layer (no global switch, thread-safe) and restored by
   :func:`merge_lora`, whose plain model may use the fast path again.
2. **efficientnet_pytorch convs.** ``Conv2dStaticSamePadding`` pads in ``forward`` and its constructor needs
   an ``image_size``; peft builds ``lora_A`` / ``lora_B`` as ``type(base_layer)(...)`` and fails on it. The
   targeted convs are switched (in place, same parameters, same keys) to :class:`StaticSamePadConv2d`, an
   ``nn.Conv2d`` with the ordinary constructor that pads in ``forward`` the same way, and a custom peft layer
   (:class:`LoraStaticSamePadConv2d`, registered through ``LoraConfig._register_custom_module``) gives
   ``lora_A`` the base conv's static padding, so the low-rank path sees the same padded input.
   :func:`merge_lora` switches them back to ``Conv2dStaticSamePadding``.
3. **BatchNorm running statistics.** The frozen EfficientNets are full of BatchNorm, whose running stats
   would drift in train mode even with frozen weights; the base would then no longer be the base and an
   adapter-only file could not reproduce the run. Every BatchNorm outside ``modules_to_save`` is switched
   (same keys) to a frozen variant that always normalises with its running statistics, as in eval mode.
   :func:`merge_lora` switches them back.
4. **Base-weight drift in attention.** peft's LoRA ``MultiheadAttention`` adds the deltas to the frozen
   ``in_proj_weight`` / ``out_proj.weight`` before each call and subtracts them afterwards; ``(W + d) - d`` is
   not ``W`` in float32, so the "frozen" weights random-walk by rounding at every step. The layer is replaced
   (custom peft mapping) by :class:`ExactLoraMultiheadAttention`, which passes the merged weights to the base
   module through ``torch.func.functional_call`` and never writes to the base.

Saving: :func:`save_lora` writes a weights-only vint_adapt checkpoint (:func:`vint_adapt.checkpoint.save_checkpoint`)
whose state_dict is peft's adapter state_dict (``get_peft_model_state_dict``: LoRA tensors only, plus any
``modules_to_save``), with the LoRA settings and a reference to the base backbone: its checkpoint path and
the file's sha256, and a sha256 of the base weights themselves, which :func:`load_lora` checks.
"""

from __future__ import annotations

import copy
import hashlib
import logging
import os
import re
from dataclasses import asdict
from pathlib import Path
from typing import Any, Iterable, Mapping

import torch
import torch.nn.functional as F
from efficientnet_pytorch.utils import Conv2dStaticSamePadding
from peft import LoraConfig, PeftModel, get_peft_model, get_peft_model_state_dict, set_peft_model_state_dict
from peft.tuners.lora.layer import Conv2d as _PeftLoraConv2d
from peft.tuners.lora.layer import MultiheadAttention as _PeftLoraMultiheadAttention
from peft.tuners.tuners_utils import BaseTunerLayer
from peft.utils.other import AuxiliaryTrainingWrapper
from torch import nn

from vint_adapt.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from vint_adapt.model.config import DEFAULT_TARGETS, TARGET_GROUPS, LoraSettings
from vint_adapt.model.surgery import swap_class

ADAPTER_KIND = "lora_adapter"

EXCLUDED_PREFIX = "decoder.sa_layer"  # the unused template layer: never adapted

log = logging.getLogger(__name__)


# --------------------------------------------------------------------------------------------------------
# Module swaps (same parameters, same state_dict keys)


class StaticSamePadConv2d(nn.Conv2d):
    """``nn.Conv2d`` with a fixed zero padding in ``forward``: ``Conv2dStaticSamePadding`` with the ordinary
    ``nn.Conv2d`` constructor (no ``image_size``), so peft can build its LoRA convs from ``type(base)``.

    ``static_padding`` holds no state, so the keys stay ``weight`` / ``bias``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.static_padding: nn.Module = nn.Identity()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return super().forward(self.static_padding(x))


class LoraStaticSamePadConv2d(_PeftLoraConv2d):
    """peft's LoRA ``Conv2d`` for :class:`StaticSamePadConv2d`: ``lora_A`` pads its input as the base does."""

    def update_layer(self, adapter_name: str, *args: Any, **kwargs: Any) -> None:
        super().update_layer(adapter_name, *args, **kwargs)
        if adapter_name in self.lora_A:
            self.lora_A[adapter_name].static_padding = copy.deepcopy(self.get_base_layer().static_padding)


class ExactLoraMultiheadAttention(_PeftLoraMultiheadAttention):
    """peft's LoRA ``nn.MultiheadAttention`` layer whose forward never writes to the frozen base weights.

    peft merges the in_proj / out_proj deltas into the base weights before each call and subtracts them
    afterwards; ``(W + d) - d`` is not ``W`` in floating point, so the frozen weights drift by rounding with
    every training step, and the base would no longer hash (or compute) like the backbone checkpoint. Here
    the merged weights are passed to the base module with ``torch.func.functional_call`` instead: the same
    result and gradients, the base ``Parameter`` objects untouched. Explicit merging is peft's own code.
    """

    def forward(self, query: torch.Tensor, *args: Any, **kwargs: Any) -> Any:
        if self.disable_adapters or self.merged:
            return super().forward(query, *args, **kwargs)
        self._check_forward_args(query, *args, **kwargs)
        base = self.get_base_layer()
        out_proj = base.out_proj  # peft's lora.Linear around the NonDynamicallyQuantizableLinear
        if out_proj.active_adapters != self.active_adapters:
            raise ValueError("LoRA MultiheadAttention: in_proj and out_proj adapters diverge")
        in_weight, out_weight = base.in_proj_weight, out_proj.get_base_layer().weight
        for adapter in self.active_adapters:
            if adapter in self.lora_A:
                in_weight = in_weight + self.get_delta_weight(adapter).to(in_weight.dtype)
                out_weight = out_weight + out_proj.get_delta_weight(adapter).to(out_weight.dtype)
        result = torch.func.functional_call(
            base, {"in_proj_weight": in_weight, "out_proj.base_layer.weight": out_weight}, (query, *args), kwargs
        )
        dtype = query.dtype
        return result[0].to(dtype), (result[1].to(dtype) if result[1] is not None else None)


class _FrozenBatchNormMixin:
    """BatchNorm that always normalises with its running statistics and never updates them (train or eval)."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        self._check_input_dim(x)  # type: ignore[attr-defined]
        return F.batch_norm(
            x, self.running_mean, self.running_var, self.weight, self.bias, False, 0.0, self.eps  # type: ignore
        )


class FrozenBatchNorm1d(_FrozenBatchNormMixin, nn.BatchNorm1d):
    """Frozen ``nn.BatchNorm1d`` (same keys)."""


class FrozenBatchNorm2d(_FrozenBatchNormMixin, nn.BatchNorm2d):
    """Frozen ``nn.BatchNorm2d`` (same keys)."""


class FrozenBatchNorm3d(_FrozenBatchNormMixin, nn.BatchNorm3d):
    """Frozen ``nn.BatchNorm3d`` (same keys)."""


_FROZEN_BN = {nn.BatchNorm1d: FrozenBatchNorm1d, nn.BatchNorm2d: FrozenBatchNorm2d, nn.BatchNorm3d: FrozenBatchNorm3d}
# What merge_lora switches back (every swapped class adds behaviour only, no state).
_RESTORE_CLASS: dict[type, type] = {
    StaticSamePadConv2d: Conv2dStaticSamePadding,
    **{frozen: plain for plain, frozen in _FROZEN_BN.items()},
}


# --------------------------------------------------------------------------------------------------------
# Targets


def _adaptable_kind(module: nn.Module) -> str | None:
    if isinstance(module, nn.MultiheadAttention):
        return "attention"
    if isinstance(module, nn.Linear):
        return "linear"
    if isinstance(module, nn.Conv2d):
        return "conv" if module.groups == 1 else None
    return None


def _refuse_out_proj(name: str) -> None:
    raise ValueError(
        f"LoRA target '{name}' is an out_proj of nn.MultiheadAttention: MultiheadAttention uses "
        "out_proj.weight directly and never calls out_proj.forward, so an adapter there would train nothing. "
        "Target the attention module instead (group 'attention', e.g. 'decoder.sa_decoder.layers.0.self_attn'):"
        " peft then adapts in_proj and out_proj together, correctly."
    )


def resolve_targets(
    model: nn.Module, targets: Iterable[str] | None = None, conv: bool = False
) -> list[str]:
    """The module names LoRA will wrap, in model order, for ``targets`` (groups and/or regexes).

    Raises ``ValueError`` for a target that matches nothing adaptable (``decoder.sa_layer`` is never
    adaptable), that names or matches an ``out_proj``, or that matches a module LoRA cannot adapt
    (e.g. a depthwise conv or a whole block).
    """
    entries = list(DEFAULT_TARGETS if targets is None else targets)
    if conv and "conv" not in entries:
        entries.append("conv")
    modules = [(n, m) for n, m in model.named_modules() if n and not _under(n, [EXCLUDED_PREFIX])]
    attention_children = {
        f"{n}.{child}" for n, m in modules if isinstance(m, nn.MultiheadAttention) for child, _ in m.named_children()
    }
    chosen: set[str] = set()
    for entry in entries:
        if "out_proj" in entry:
            _refuse_out_proj(entry)
        is_group = entry in TARGET_GROUPS
        pattern = re.compile(TARGET_GROUPS.get(entry, entry))
        matched = 0
        for name, module in modules:
            if not pattern.fullmatch(name):
                continue
            if name in attention_children:
                _refuse_out_proj(name)
            if _adaptable_kind(module) is None:
                if is_group and isinstance(module, nn.Identity):
                    continue  # e.g. compress_goal_enc of a 512-wide goal adapter
                raise ValueError(
                    f"LoRA target '{entry}' matches '{name}' ({type(module).__name__}), which LoRA cannot adapt: "
                    "only nn.Linear, nn.MultiheadAttention and dense (groups=1) Conv2d modules"
                )
            chosen.add(name)
            matched += 1
        if not matched and not is_group:
            raise ValueError(
                f"LoRA target '{entry}' matches no adaptable module of the model (it is re.fullmatch-ed against "
                f"module names; '{EXCLUDED_PREFIX}' is the unused template layer and is never adapted)"
            )
    if not chosen:
        raise ValueError(f"LoRA targets {entries} select no module of the model")
    return [name for name, _ in modules if name in chosen]


# --------------------------------------------------------------------------------------------------------
# Apply / count


def trainable_parameters(model: nn.Module) -> tuple[int, int]:
    """``(trainable, total)`` parameter counts of ``model`` (shared parameters counted once)."""
    seen: dict[int, nn.Parameter] = {}
    for param in model.parameters():
        seen.setdefault(id(param), param)
    trainable = sum(p.numel() for p in seen.values() if p.requires_grad)
    return trainable, sum(p.numel() for p in seen.values())


def _under(name: str, prefixes: Iterable[str]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _encoder_layers(model: nn.Module) -> list[nn.TransformerEncoderLayer]:
    return [m for m in model.modules() if isinstance(m, nn.TransformerEncoderLayer)]


def _disable_fast_path(model: nn.Module) -> None:
    """Make torch's eval-mode fused encoder-layer path impossible for every layer holding an adapter."""
    for layer in _encoder_layers(model):
        wrapped = any(isinstance(m, (BaseTunerLayer, AuxiliaryTrainingWrapper)) for m in layer.modules())
        if wrapped and not hasattr(layer, "_lora_fastpath_flag"):
            layer._lora_fastpath_flag = layer.activation_relu_or_gelu
            # TransformerEncoderLayer.forward takes the fused path only if this flag is 1 (relu) or 2 (gelu);
            # the regular path calls layer.activation and ignores it.
            layer.activation_relu_or_gelu = 0


def apply_lora(
    model: nn.Module,
    rank: int = 8,
    alpha: float = 16.0,
    dropout: float = 0.0,
    targets: list[str] | None = None,
    conv: bool = False,
    modules_to_save: list[str] | None = None,
    verbose: bool = True,
) -> PeftModel:
    """Wrap a :class:`~vint_adapt.model.vint.ViNT` with peft LoRA adapters; everything else is frozen.

    ``rank`` / ``alpha`` / ``dropout``: LoRA ``r``, ``lora_alpha`` (scaling ``alpha / rank``) and
    ``lora_dropout``. ``targets``: groups of :data:`TARGET_GROUPS` or module-name regexes (default
    :data:`DEFAULT_TARGETS`; see :func:`resolve_targets` for what is refused). ``conv``: also adapt the
    EfficientNet convolutions. ``modules_to_save``: exact module names trained in full (peft
    ``modules_to_save``), e.g. a freshly initialised goal adapter.

    The model is modified in place (peft injects into it; ``result.get_base_model() is model``) and
    returned as a ``PeftModel``: call it like the ViNT (``result(obs_img, goal)``); ViNT attributes and
    methods are reachable through it. The trainable-parameter count and fraction are printed (``verbose``)
    and available as :func:`trainable_parameters`. Frozen BatchNorm layers keep their running statistics in
    train mode too, and adapted Transformer layers never take the eval fast path (see the module docs).
    """
    if isinstance(model, PeftModel) or any(isinstance(m, BaseTunerLayer) for m in model.modules()):
        raise ValueError("apply_lora: the model already holds peft adapters; merge_lora it or start from a plain ViNT")
    if rank <= 0:
        raise ValueError(f"apply_lora: rank must be positive, got {rank}")
    settings = LoraSettings(
        rank=int(rank), alpha=float(alpha), dropout=float(dropout),
        targets=list(DEFAULT_TARGETS if targets is None else targets), conv=bool(conv),
        modules_to_save=list(modules_to_save or []),
    )
    names = resolve_targets(model, settings.targets, settings.conv)
    # a module trained in full (modules_to_save) needs no LoRA: drop targets inside it
    names = [t for t in names if not any(_under(t, [m]) for m in settings.modules_to_save)]
    named = dict(model.named_modules())
    for name in settings.modules_to_save:
        if name not in named:
            raise ValueError(f"apply_lora: modules_to_save entry '{name}' is not a module of the model")
        if _under(name, [EXCLUDED_PREFIX]) or any(_under(t, [name]) or _under(name, [t]) for t in names):
            raise ValueError(
                f"apply_lora: modules_to_save entry '{name}' overlaps a LoRA target or the unused sa_layer"
            )
    param_order = {n: list(m._parameters) for n, m in model.named_modules()}

    for name in names:  # plain or fast (vint_adapt.model.fast) alike: peft needs the ordinary constructor
        if isinstance(named[name], Conv2dStaticSamePadding):
            swap_class(named[name], StaticSamePadConv2d)
    for name, module in named.items():
        if type(module) in _FROZEN_BN and module.track_running_stats and not _under(name, settings.modules_to_save):
            swap_class(module, _FROZEN_BN[type(module)])

    config = LoraConfig(
        r=settings.rank,
        lora_alpha=settings.alpha,
        lora_dropout=settings.dropout,
        # one anchored alternation of the exact names: it cannot match decoder.sa_layer or anything unlisted
        target_modules="^(?:" + "|".join(re.escape(n) for n in names) + ")$",
        modules_to_save=settings.modules_to_save or None,
        bias="none",
    )
    config._register_custom_module(
        {nn.MultiheadAttention: ExactLoraMultiheadAttention, StaticSamePadConv2d: LoraStaticSamePadConv2d}
    )
    peft_model = get_peft_model(model, config)
    _disable_fast_path(peft_model)

    wrapped = [n for n, m in model.named_modules() if isinstance(m, BaseTunerLayer)]
    for name in wrapped:
        if _under(name, [EXCLUDED_PREFIX]):
            raise AssertionError(f"apply_lora: an adapter landed on the unused template layer ({name})")
        if name.endswith("out_proj") and not name.endswith("self_attn.base_layer.out_proj"):
            _refuse_out_proj(name)
    peft_model.lora_settings = settings
    peft_model._lora_param_order = param_order
    if verbose:
        trainable, total = trainable_parameters(peft_model)
        log.info(
            f"LoRA r={settings.rank} alpha={settings.alpha:g} on {len(names)} modules: trainable "
            f"{trainable:,} / {total:,} parameters ({100.0 * trainable / total:.3f} %)"
        )
    return peft_model


# --------------------------------------------------------------------------------------------------------
# Base weights, hashes


def _is_adapter_key(key: str) -> bool:
    parts = key.split(".")
    return "modules_to_save" in parts or any(p.startswith("lora_") for p in parts)


def base_state_dict(model: nn.Module, exclude: Iterable[str] = ()) -> dict[str, torch.Tensor]:
    """The base (un-adapted) weights of a LoRA model under their official keys: adapter tensors dropped,
    peft's ``base_layer`` / ``original_module`` levels removed, modules under ``exclude`` (those trained in
    full, ``modules_to_save``: stored in the adapter file, not part of the base) left out. For a plain
    model, its state_dict minus ``exclude``."""
    exclude = tuple(f"{name}." for name in exclude)
    base = model.get_base_model() if isinstance(model, PeftModel) else model
    if any(getattr(m, "merged", False) for m in base.modules() if isinstance(m, BaseTunerLayer)):
        raise ValueError("base_state_dict: adapters are merged into the base weights; unmerge them first")
    out: dict[str, torch.Tensor] = {}
    for key, value in base.state_dict().items():
        if _is_adapter_key(key):
            continue
        official = ".".join(p for p in key.split(".") if p not in ("base_layer", "original_module"))
        if not official.startswith(exclude):
            out[official] = value
    return out


def state_dict_sha256(state_dict: Mapping[str, torch.Tensor]) -> str:
    """Order-independent sha256 of a state_dict's keys, dtypes, shapes and bytes."""
    digest = hashlib.sha256()
    for key in sorted(state_dict):
        tensor = state_dict[key].detach().cpu().contiguous()
        digest.update(f"{key}|{tensor.dtype}|{tuple(tensor.shape)}|".encode())
        digest.update(tensor.reshape(-1).view(torch.uint8).numpy().tobytes())
    return digest.hexdigest()


def file_sha256(path: str | os.PathLike) -> str:
    """sha256 of a file's bytes (the content hash recorded for the base backbone checkpoint)."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for chunk in iter(lambda: handle.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


# --------------------------------------------------------------------------------------------------------
# Save / load / merge


def save_lora(
    model: PeftModel, path: str | os.PathLike, base_checkpoint: str | os.PathLike | None = None, **meta: Any
) -> Path:
    """Write ONLY the adapter of a :func:`apply_lora` model, with a reference to its base backbone.

    The file is a weights-only vint_adapt checkpoint (``save_checkpoint``): ``state_dict`` is peft's adapter
    state_dict (``get_peft_model_state_dict``: the LoRA A/B tensors, plus ``modules_to_save`` weights if
    any); metadata: ``kind="lora_adapter"``, ``lora`` (the :class:`LoraSettings` as a dict), ``base``
    (``checkpoint`` path and its file ``sha256`` when ``base_checkpoint`` is given, and ``state_sha256`` of the
    base weights, always), ``model_config`` and ``peft_version``. Extra ``meta`` (plain data) is stored too.
    """
    import peft

    if not isinstance(model, PeftModel) or not hasattr(model, "lora_settings"):
        raise TypeError("save_lora expects a model returned by apply_lora / load_lora")
    state = get_peft_model_state_dict(model)
    base = {
        "checkpoint": None if base_checkpoint is None else str(base_checkpoint),
        "sha256": None if base_checkpoint is None else file_sha256(base_checkpoint),
        "state_sha256": state_dict_sha256(base_state_dict(model, model.lora_settings.modules_to_save)),
    }
    vint = model.get_base_model()
    config = vint.config_dict() if hasattr(vint, "config_dict") else None
    return save_checkpoint(
        path, state, kind=ADAPTER_KIND, lora=asdict(model.lora_settings), base=base, model_config=config,
        goal_encoder_class=type(vint.goal_encoder).__name__ if hasattr(vint, "goal_encoder") else None,
        peft_version=peft.__version__, **meta,
    )


def load_lora(base_model: nn.Module, adapter_path: str | os.PathLike, check_base: bool = True) -> PeftModel:
    """Rebuild a LoRA run on ``base_model`` (modified in place) from a :func:`save_lora` file.

    With ``check_base`` the base weights must hash to the ``state_sha256`` recorded at save time (otherwise
    the run's outputs cannot be reproduced) and a ``CheckpointError`` names both hashes and the recorded
    base checkpoint. Every adapter tensor of the file must fit the rebuilt adapters, and vice versa.
    """
    payload = load_checkpoint(adapter_path)
    if payload.get("kind") != ADAPTER_KIND:
        raise CheckpointError(f"{adapter_path}: not a LoRA adapter file (kind={payload.get('kind')!r})")
    base = payload.get("base") or {}
    if check_base:
        found = state_dict_sha256(base_state_dict(base_model, payload["lora"].get("modules_to_save") or ()))
        if found != base.get("state_sha256"):
            raise CheckpointError(
                f"{adapter_path}: adapter was trained on base weights with sha256 {base.get('state_sha256')} "
                f"(checkpoint {base.get('checkpoint')}), but the given base model hashes to {found}; "
                "load the matching backbone (or pass check_base=False)"
            )
    model = apply_lora(base_model, **payload["lora"], verbose=False)
    state = payload["state_dict"]
    expected = set(get_peft_model_state_dict(model))
    missing, unexpected = sorted(expected - set(state)), sorted(set(state) - expected)
    if missing or unexpected:
        raise CheckpointError(
            f"{adapter_path}: adapter tensors do not fit the rebuilt adapters: missing {missing[:8]}, "
            f"unexpected {unexpected[:8]}"
        )
    set_peft_model_state_dict(model, state)
    return model


def merge_lora(model: PeftModel) -> nn.Module:
    """Merge the adapters into the weights and return the plain ViNT: official keys in the official order,
    no peft modules, efficientnet_pytorch's ``Conv2dStaticSamePadding`` and ordinary BatchNorm restored,
    the eval fast path allowed again, parameters trainable as in a fresh ViNT (``decoder.sa_layer`` frozen).
    Outputs equal the LoRA model's up to float rounding. ``model`` is consumed (its modules are reused).
    """
    if not isinstance(model, PeftModel):
        raise TypeError("merge_lora expects a model returned by apply_lora / load_lora")
    param_order: dict[str, list[str]] = getattr(model, "_lora_param_order", {})
    plain = model.merge_and_unload()
    for name, module in plain.named_modules():
        if type(module) in _RESTORE_CLASS:
            swap_class(module, _RESTORE_CLASS[type(module)])
        if isinstance(module, nn.TransformerEncoderLayer) and hasattr(module, "_lora_fastpath_flag"):
            module.activation_relu_or_gelu = module._lora_fastpath_flag
            del module._lora_fastpath_flag
        order = param_order.get(name)
        if order and list(module._parameters) != order and set(module._parameters) == set(order):
            params = dict(module._parameters)  # peft re-registers merged weights last: restore the order
            module._parameters.clear()
            module._parameters.update((key, params[key]) for key in order)
    leftovers = [n for n, m in plain.named_modules() if isinstance(m, (BaseTunerLayer, AuxiliaryTrainingWrapper))]
    if leftovers:
        raise AssertionError(f"merge_lora: peft modules left after merging: {leftovers[:8]}")
    plain.requires_grad_(True)
    sa_layer = getattr(getattr(plain, "decoder", None), "sa_layer", None)
    if sa_layer is not None:
        sa_layer.requires_grad_(False)
    return plain
