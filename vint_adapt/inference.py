"""Closed-loop inference: a stepping ViNT policy with a rolling per-frame feature cache, and export.

Consecutive control steps share P of their P+1 context frames, so :class:`ViNTPolicy` encodes only the new
frame each step and keeps the last P+1 observation tokens (in eval mode a frame's token depends on that
frame only). The result equals ``model(obs_img, goal)`` on the same context window within float rounding
(tests/test_inference.py). Until P+1 frames have been seen, the window is padded with the first frame
(oldest slots), i.e. the same as feeding the full model that frame repeated.

For speed the policy runs an *inference copy* of the model (the caller's model is untouched):
:func:`vint_adapt.model.fast.optimize_for_speed` forwards and, with ``fold_bn=True``, every BatchNorm folded
into the conv before it (eval statistics only; exact up to rounding). By default (``trace=True``) the frame
encoder, the decoder and the image goal encoder then run as frozen TorchScript graphs, traced on first use for
each input shape (GPS control step 15.4 -> 9.7 ms on the 2-core CPU). The image goal encoder still runs each
step, on ``cat(current frame, goal)``: it cannot be cached.

:func:`export_torchscript` writes a traced TorchScript of the eval model's full forward whose outputs match
eager (tests check it).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch
from torch import nn

from vint_adapt.data.transforms import normalize_frames
from vint_adapt.model.config import IMAGE_SIZE
from vint_adapt.model.fast import enable_inference_paths, optimize_for_speed


# ------------------------------------------------------------------------------------------- BN folding
def _fold_conv_bn(conv: nn.Conv2d, bn: nn.BatchNorm2d) -> None:
    """conv ← bn∘conv (eval statistics), in place; the caller replaces ``bn`` by Identity."""
    with torch.no_grad():
        scale = bn.weight / torch.sqrt(bn.running_var + bn.eps)
        weight = conv.weight * scale.view(-1, 1, 1, 1)
        bias = bn.bias - bn.running_mean * scale
        if conv.bias is not None:
            bias = bias + conv.bias * scale
        conv.weight = nn.Parameter(weight.contiguous(memory_format=torch.channels_last)
                                   if conv.weight.is_contiguous(memory_format=torch.channels_last)
                                   and not conv.weight.is_contiguous() else weight)
        conv.bias = nn.Parameter(bias)


def fold_batchnorm(model: nn.Module) -> nn.Module:
    """Fold every efficientnet_pytorch ``conv → BN`` pair of ``model`` (eval mode only), in place.

    Changes the module tree (BNs become ``Identity``, convs gain biases): use on an inference copy.
    """
    from efficientnet_pytorch.model import EfficientNet, MBConvBlock

    model.eval()
    pairs = []
    for module in model.modules():
        if isinstance(module, EfficientNet):
            pairs += [(module, "_conv_stem", "_bn0"), (module, "_conv_head", "_bn1")]
        elif isinstance(module, MBConvBlock):
            if module._block_args.expand_ratio != 1:
                pairs.append((module, "_expand_conv", "_bn0"))
            pairs += [(module, "_depthwise_conv", "_bn1"), (module, "_project_conv", "_bn2")]
    for owner, conv_name, bn_name in pairs:
        bn = getattr(owner, bn_name)
        if isinstance(bn, nn.BatchNorm2d):
            _fold_conv_bn(getattr(owner, conv_name), bn)
            setattr(owner, bn_name, nn.Identity())
    return model


def inference_copy(model: nn.Module, fold_bn: bool = True, channels_last: bool = True, traceable: bool = False) -> nn.Module:
    """An eval-mode, no-grad copy of ``model`` with the fast forward (and BN folded if ``fold_bn``).

    ``traceable=True`` keeps plain ``F.conv2d`` / ``F.silu`` ops only (no custom kernels): the form that
    TorchScript freezing optimises best (measured in ``benchmarks/bench_model.py``).
    """
    fast = copy.deepcopy(model).eval()
    fast.requires_grad_(False)
    optimize_for_speed(fast, channels_last=channels_last, small_maps=not traceable)
    if not traceable:
        enable_inference_paths(fast)
    if fold_bn:
        fold_batchnorm(fast)
    return fast


# --------------------------------------------------------------------------------------------- the policy
DECODER_PARTS = ("decoder", "dist_predictor", "action_predictor")  # what ``decode`` runs
def _as_normalized_frames(frame: Any) -> torch.Tensor:
    """uint8 ``[H, W, 3]`` / ``[B, H, W, 3]`` or normalised float ``[3, H, W]`` / ``[B, 3, H, W]`` → ``[B, 3, H, W]``."""
    if isinstance(frame, np.ndarray):
        frame = torch.from_numpy(np.ascontiguousarray(frame))
    if frame.dtype == torch.uint8:
        if frame.dim() == 3:
            frame = frame.unsqueeze(0)
        if frame.shape[-1] != 3:
            raise ValueError(f"uint8 frames must be [B, H, W, 3], got {tuple(frame.shape)}")
        return normalize_frames(frame.permute(0, 3, 1, 2))
    if frame.dim() == 3:
        frame = frame.unsqueeze(0)
    if frame.shape[1] != 3:
        raise ValueError(f"normalised frames must be [B, 3, H, W], got {tuple(frame.shape)}")
    return frame.float()


class _Method(nn.Module):
    """One method of the model (``encode_frames``, ``goal_token``, ``decode``) as a module to trace."""

    def __init__(self, model: nn.Module, name: str) -> None:
        super().__init__()
        self.model, self.name = model, name

    def forward(self, *inputs: Any) -> Any:
        return getattr(self.model, self.name)(*inputs)


class _TracedPerSignature:
    """Run ``module`` as a frozen TorchScript graph, traced once per input signature (shape, dtype, device).

    At batch 1 the eager encoder and decoder spend most of their time in Python and per-op dispatch; a
    frozen graph removes that and lets oneDNN keep its prepacked conv weights. Same ops, same results.
    """

    def __init__(self, module: nn.Module) -> None:
        self.module = module.eval()
        self._graphs: dict[tuple, torch.jit.ScriptModule] = {}

    def __call__(self, *inputs: torch.Tensor):
        key = tuple((tuple(t.shape), t.dtype, t.device) for t in inputs)
        graph = self._graphs.get(key)
        if graph is None:
            import warnings

            with torch.no_grad(), warnings.catch_warnings():
                warnings.simplefilter("ignore", torch.jit.TracerWarning)
                graph = torch.jit.freeze(torch.jit.trace(self.module, inputs, check_trace=False))
            self._graphs[key] = graph
        return graph(*inputs)


class ViNTPolicy:
    """Step a ViNT over a stream of frames, encoding each frame once.

    ``step(frame, goal) -> (dist [B, 1], actions [B, H, 4 or 2])``; ``frame`` is the new current frame
    (uint8 ``[H, W, 3]`` / ``[B, H, W, 3]``, or ImageNet-normalised float ``[B, 3, H, W]``); ``goal`` is what
    the goal encoder takes (for the image goal encoder a goal frame in the same formats). ``reset()`` starts
    a new episode. ``optimize=False`` runs the caller's model as is (no copy). ``decoder_dtype=torch.bfloat16``
    runs the Transformer and heads in bf16 (faster at batch 1 on CPUs with bf16 support; not exact).
    """

    def __init__(self, model: nn.Module, optimize: bool = True, fold_bn: bool = True, channels_last: bool = True,
                 decoder_dtype: torch.dtype = torch.float32, trace: bool = True) -> None:
        trace = trace and optimize
        self.model = (inference_copy(model, fold_bn=fold_bn, channels_last=channels_last, traceable=trace)
                      if optimize else model.eval())
        # the Transformer and heads read ~60 MB of weights for 7 tokens: at batch 1 they are bound by memory
        # bandwidth, so bf16 weights halve their time (opt-in: outputs move by ~1e-3, no longer exact)
        self.decoder_dtype = decoder_dtype
        if decoder_dtype != torch.float32:
            if not optimize:
                raise ValueError("decoder_dtype needs optimize=True (it converts the inference copy)")
            for name in DECODER_PARTS:
                getattr(self.model, name).to(decoder_dtype)
        self.context = int(self.model.context_size) + 1
        self._tokens: torch.Tensor | None = None  # [B, P+1, D], oldest first
        self._current: torch.Tensor | None = None  # the normalised newest frame
        self._image_goal = hasattr(self.model.goal_encoder, "late_fusion")
        self._encode_frame = _Method(self.model, "encode_frames")
        self._encode_goal = _Method(self.model, "goal_token")
        self._decode = _Method(self.model, "decode")
        if trace:  # the adapters' goals may not be tensors: only the image goal encoder is traced
            self._encode_frame = _TracedPerSignature(self._encode_frame)
            self._decode = _TracedPerSignature(self._decode)
            if self._image_goal:
                self._encode_goal = _TracedPerSignature(self._encode_goal)

    def reset(self) -> None:
        self._tokens = None
        self._current = None

    @property
    def device(self) -> torch.device:
        return next(self.model.parameters()).device

    @torch.no_grad()
    def encode_frame(self, frame: torch.Tensor) -> torch.Tensor:
        """Observation token ``[B, D]`` of one normalised frame ``[B, 3, H, W]``."""
        return self._encode_frame(frame)

    @torch.no_grad()
    def step(self, frame: Any, goal: Any) -> tuple[torch.Tensor, torch.Tensor]:
        """(dist, actions) for the new camera frame and a goal: :meth:`observe` then :meth:`decide`."""
        self.observe(frame)
        return self.decide(goal)

    @torch.no_grad()
    def observe(self, frame: Any) -> tuple[torch.Tensor, torch.Tensor]:
        """Take in the new frame: encode it once and shift it into the context. Returns (the context's observation
        tokens ``[B, P+1, D]``, the normalised current frame ``[B, 3, H, W]``), e.g. to score many goals."""
        current = _as_normalized_frames(frame).to(self.device)
        token = self.encode_frame(current).unsqueeze(1)
        if self._tokens is None or self._tokens.shape[0] != token.shape[0]:
            self._tokens = token.expand(-1, self.context, -1).clone()
        else:
            self._tokens = torch.cat([self._tokens[:, 1:], token], dim=1)
        self._current = current
        return self._tokens, current

    @torch.no_grad()
    def decide(self, goal: Any) -> tuple[torch.Tensor, torch.Tensor]:
        """(dist, actions) for ``goal`` from the context :meth:`observe` last took in."""
        current = self._current
        if self._image_goal and not (isinstance(goal, torch.Tensor) and goal.dtype.is_floating_point and goal.dim() == 4):
            goal = _as_normalized_frames(goal)
        if isinstance(goal, torch.Tensor):
            goal = goal.to(self.device)
        tokens = torch.cat([self._tokens, self._encode_goal(current, goal)], dim=1).to(self.decoder_dtype)
        dist, actions = self._decode(tokens)
        return dist.float(), actions.float()


# ------------------------------------------------------------------------------------------------- export
class _TraceableViNT(nn.Module):
    def __init__(self, model: nn.Module) -> None:
        super().__init__()
        self.model = model

    def forward(self, obs_img: torch.Tensor, goal: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.model(obs_img, goal)


def export_torchscript(
    model: nn.Module,
    path: str | None = None,
    example_inputs: tuple[torch.Tensor, torch.Tensor] | None = None,
    fold_bn: bool = True,
    freeze: bool = True,
) -> torch.jit.ScriptModule:
    """Trace the eval model's ``forward(obs_img, goal)`` to TorchScript (and save it to ``path`` if given).

    ``example_inputs`` default to a batch-1 image-goal example at 64x85; pass your goal's example for other
    goal encoders. The traced module takes fixed-rank tensors; batch size may change. Works on a copy.
    """
    export = copy.deepcopy(model).eval()
    export.requires_grad_(False)
    optimize_for_speed(export, channels_last=False, small_maps=False)  # plain ops only: F.silu, F.conv2d
    if fold_bn:
        fold_batchnorm(export)
    if example_inputs is None:
        device = next(model.parameters()).device
        example_inputs = (
            torch.zeros(1, 3 * (model.context_size + 1), *IMAGE_SIZE, device=device),
            torch.zeros(1, 3, *IMAGE_SIZE, device=device),
        )
    import warnings

    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore", torch.jit.TracerWarning)
        traced = torch.jit.trace(_TraceableViNT(export).eval(), example_inputs, check_trace=False)
        traced.eval()
        if freeze:
            traced = torch.jit.freeze(traced)
    if path is not None:
        from vint_adapt.atomic import atomic_write

        with atomic_write(path) as handle:
            torch.jit.save(traced, handle)
    return traced


def load_torchscript(path: str, map_location: str | torch.device | None = None) -> torch.jit.ScriptModule:
    """Load a module written by :func:`export_torchscript`."""
    return torch.jit.load(str(path), map_location=map_location)


__all__ = [
    "ViNTPolicy", "export_torchscript", "load_torchscript", "fold_batchnorm", "inference_copy",
]
