"""A new goal adapter's tokens on the scale the pretrained decoder reads: match them to the observation tokens.

Measured on the shipped backbone and a target batch (results/README.md, session 11): its observation tokens
have a mean L2 norm of ~134 and its own image-goal tokens ~284, while a freshly initialised GPS adapter emits
tokens of norm ~0.8 that vary by ~1 % across goals. Next to tokens 200-400x larger the goal is, to the pretrained
Transformer and output MLP, almost absent: with the backbone frozen the adapter would have to grow its output
by that factor through Adam steps of ~lr each, and whole-model fine-tuning fits the target data far worse than
a model trained from scratch.

:func:`match_goal_token_scale` multiplies the goal pathway's last Linear (weights and bias) by one gain, so
the mean goal-token norm equals the mean observation-token norm on the given batches. Only the scale
changes, so what the adapter tells goals apart by is kept.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable

import torch
from torch import nn

from vint_adapt.model.hooks import run_hooked, unwrapped
from vint_adapt.model.vint import GOAL_ADAPTER_MODULES


def goal_output_layer(model: nn.Module) -> nn.Linear | None:
    """The last ``nn.Linear`` of the goal pathway (goal encoder, then its compression), or None."""
    net = unwrapped(model)
    linears = [m for name in GOAL_ADAPTER_MODULES for m in getattr(net, name).modules() if isinstance(m, nn.Linear)]
    return linears[-1] if linears else None


@torch.no_grad()
def token_norms(model: nn.Module, batches: Iterable[Any], forward: Callable[[Any], Any]) -> tuple[float, float]:
    """(mean observation-token L2 norm, mean goal-token L2 norm) over ``batches``, in eval mode."""
    net = unwrapped(model)
    sums = {"obs": [0.0, 0], "goal": [0.0, 0]}

    def record(kind: str) -> Callable[..., None]:
        def hook(_module: nn.Module, _inputs: Any, output: torch.Tensor) -> None:
            norms = output.detach().float().reshape(-1, output.shape[-1]).norm(dim=-1)
            sums[kind][0] += norms.sum().item()
            sums[kind][1] += norms.numel()
        return hook

    run_hooked(model, batches, forward,
               [(net.compress_obs_enc, record("obs")), (net.compress_goal_enc, record("goal"))])
    if not sums["obs"][1] or not sums["goal"][1]:
        raise ValueError("token norms need at least one batch through both token paths")
    return sums["obs"][0] / sums["obs"][1], sums["goal"][0] / sums["goal"][1]


@torch.no_grad()
def match_goal_token_scale(model: nn.Module, batches: list[Any], forward: Callable[[Any], Any]
                           ) -> tuple[float, float, float]:
    """Scale the goal pathway's last Linear so goal tokens have the observation tokens' mean norm.

    Returns ``(gain, goal norm before, goal norm after)``; the gain is 1 when the pathway has no Linear or
    its tokens are all zero. A pathway whose output is not linear in that layer (e.g. a norm after it)
    reports an ``after`` that differs from the observation norm: the caller sees it in the log.
    """
    layer = goal_output_layer(model)
    obs_norm, goal_norm = token_norms(model, batches, forward)
    if layer is None or goal_norm <= 0:
        return 1.0, goal_norm, goal_norm
    gain = obs_norm / goal_norm
    layer.weight.mul_(gain)
    if layer.bias is not None:
        layer.bias.mul_(gain)
    return gain, goal_norm, token_norms(model, batches, forward)[1]
