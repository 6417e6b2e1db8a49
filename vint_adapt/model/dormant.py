"""Dormant ReLU units of the decoder MLP: find them on data and revive them without changing the model's outputs.

Measured on the shipped backbone (results/README.md, session 11): on a batch of target windows 93-96 % of the
units of ViNT's 512-256-128 decoder MLP layers never fire, on source windows too, so a fine-tuned model
passes everything through about 8 units of its 128-wide layer, and a dead ReLU gets no gradient to come back.
ReDo (Sokar et al., ICML 2023) scores each unit by its mean activation over a batch relative to its layer's
mean; a unit at or below a threshold tau is dormant. Reviving one re-initialises its incoming weights and zeroes
its outgoing weights: the outputs stay exactly as they were, and the unit trains again.

The MLP is the architecture's ``decoder_mlp()`` (Linear layers each followed by a ReLU, in order) and
``output_heads()`` (the Linears reading the last one); both ViNT and GNM declare them.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable

import torch
from torch import nn

from vint_adapt.model.hooks import run_hooked, unwrapped


def relu_chain(model: nn.Module) -> list[tuple[nn.Linear, list[nn.Linear]]]:
    """(ReLU-followed Linear, the Linears that read its output) for each layer of the model's decoder MLP."""
    net = unwrapped(model)
    layers, heads = list(net.decoder_mlp()), list(net.output_heads())
    return [(layer, [layers[i + 1]] if i + 1 < len(layers) else heads) for i, layer in enumerate(layers)]


@torch.no_grad()
def dormancy_scores(model: nn.Module, batches: Iterable[Any], forward: Callable[[Any], Any]) -> list[torch.Tensor]:
    """Per layer of the decoder MLP, each unit's mean activation over ``batches`` divided by its layer's mean.

    ``forward(batch)`` runs the model on one batch; the model is in eval mode meanwhile (no dropout).
    A score of 0 is a unit that never fired on these batches.
    """
    chain = relu_chain(model)
    sums = [torch.zeros(layer.out_features, dtype=torch.float64) for layer, _ in chain]
    rows = [0]

    def record(index: int) -> Callable[..., None]:
        def hook(_module: nn.Module, _inputs: Any, output: torch.Tensor) -> None:
            activation = torch.relu(output.detach().float()).reshape(-1, output.shape[-1])
            sums[index] += activation.sum(0).double().cpu()
            if index == 0:
                rows[0] += activation.shape[0]
        return hook

    run_hooked(model, batches, forward, [(layer, record(i)) for i, (layer, _) in enumerate(chain)])
    if rows[0] == 0:
        raise ValueError("dormancy scoring got no batches")
    means = [s / rows[0] for s in sums]
    return [(m / m.mean().clamp_min(1e-12)).float() for m in means]


def _trains(layer: nn.Linear) -> bool:
    return layer.weight.requires_grad and (layer.bias is None or layer.bias.requires_grad)


@torch.no_grad()
def revive_dormant_units(model: nn.Module, scores: list[torch.Tensor], tau: float,
                         generator: torch.Generator | None = None) -> list[int]:
    """Re-initialise the incoming weights of every unit scoring ``<= tau`` and zero its outgoing weights.

    Layers that do not train (frozen, or under LoRA), or whose readers do not, are left alone: a revived unit
    there could never contribute. Returns the number of units revived per layer.
    """
    if tau < 0:
        raise ValueError(f"the dormancy threshold must be >= 0, got {tau}")
    revived, silenced = [], []
    for (layer, readers), score in zip(relu_chain(model), scores):
        dormant = torch.nonzero(score <= tau).flatten().to(layer.weight.device)
        if not len(dormant) or not _trains(layer) or not all(_trains(r) for r in readers):
            revived.append(0)
            continue
        bound = 1.0 / layer.in_features ** 0.5  # nn.Linear's default initialisation for this fan-in
        weight = torch.empty(len(dormant), layer.in_features).uniform_(-bound, bound, generator=generator)
        layer.weight[dormant] = weight.to(layer.weight)
        if layer.bias is not None:
            bias = torch.empty(len(dormant)).uniform_(-bound, bound, generator=generator)
            layer.bias[dormant] = bias.to(layer.bias)
        silenced.append((readers, dormant))
        revived.append(len(dormant))
    # after every re-initialisation, so a reader's own fresh rows cannot bring back a revived unit's output
    for readers, dormant in silenced:
        for reader in readers:
            reader.weight[:, dormant] = 0.0
    return revived
