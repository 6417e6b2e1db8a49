"""Localisation by the policy's own frame encoding (``graph.localize=features``): no extra forward per node.

Why: the distance head scores a node by running the goal encoder (an EfficientNet over the current frame and
the node's image, stacked) and the Transformer once per candidate, so a belief filter over 16 candidates costs
three policy steps a control step (results/README.md, session 33: 81 ms against the policy's 27 ms). ViNT
already encodes every camera frame once into an observation token (``ViNT.encode_frames``); a node's image is
such a frame, so its token can be computed once, when the map is loaded, and the current frame's token is the
one the policy step computes anyway. How far apart two tokens are is then a matrix-vector product.

``FeatureLocalizer`` is a :class:`~vint_adapt.navigation.localize.Localizer` (same candidates, plan following
and planning graph) whose ``score`` is that feature gap, converted to frames so the window rule's thresholds,
the belief filter's temperature and the subgoal rule read it as they read the head's distance: a gap of
``1 - cosine similarity`` is scaled so that the median gap between nodes joined by a traversal edge equals
that edge's median length in frames. The scale comes from the map's own images; poses are never read. It
returns no actions (as a distance-only model): the subgoal is driven to by one policy step.

Measured (session 34, val town, 300 m routes): it does not localise, within 2 nodes 0.17 of the steps inside the
belief filter against the head's 0.92, at 0.7 ms a localisation. The tokens are made for steering and carry the
road's shape near the car, which many places share; like the pixels, it is a baseline for what a localiser must
tell apart.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
import torch
import torch.nn.functional as F

from vint_adapt.navigation.localize import Localizer
from vint_adapt.navigation.topomap import TRAVERSAL


class FeatureLocalizer(Localizer):
    """``base``'s map, candidates and planning graph, its nodes scored by the gap between observation tokens of
    ``encode`` (normalised frames ``[N, 3, H, W]`` -> tokens ``[N, D]``) in frames (module docstring)."""

    def __init__(self, base: Localizer, encode: Callable[[torch.Tensor], torch.Tensor], batch_size: int = 64) -> None:
        self.__dict__.update(base.__dict__)  # the same map, graph and plan list (no copy of the node images)
        self.encode = encode
        with torch.no_grad():
            tokens = [encode(self.node_images[i:i + batch_size]) for i in range(0, len(self.node_images), batch_size)]
        self.node_tokens = F.normalize(torch.cat(tokens).float(), dim=1) if tokens else torch.zeros(0, 1)
        self.frames_per_gap = traversal_scale(self.topomap.edges, self.node_tokens)

    def score(self, context: Any, nodes: np.ndarray) -> tuple[np.ndarray, None]:
        """(the feature gap in frames ``[N]`` from the current frame to each of ``nodes``, None): ``context`` is a
        stepper's (observation tokens ``[1, P+1, D]``, current frame), whose last token is the current frame's, or
        the normalised stacked frames ``[1, 3(P+1), H, W]`` (the current frame is then encoded here)."""
        if isinstance(context, tuple):
            current = context[0][0, -1]
        else:
            with torch.no_grad():
                current = self.encode(context[:, -3:])[0]
        return self._frames_from(current, self.node_tokens[torch.as_tensor(nodes)]), None

    def distances_from_nodes(self, goal: torch.Tensor) -> np.ndarray:
        """The feature gap in frames from every node to a uint8 goal image ``[1, 3, H, W]``."""
        from vint_adapt.data.transforms import normalize_frames

        with torch.no_grad():
            token = self.encode(normalize_frames(goal))[0]
        return self._frames_from(token, self.node_tokens)

    def _frames_from(self, token: torch.Tensor, node_tokens: torch.Tensor) -> np.ndarray:
        """The gap in frames between one token ``[D]`` and unit node tokens ``[N, D]``."""
        similarity = node_tokens @ F.normalize(token.float(), dim=0)
        return (self.frames_per_gap * (1.0 - similarity)).double().numpy()


def traversal_scale(edges: np.ndarray, tokens: torch.Tensor) -> float:
    """Frames per unit of ``1 - cosine similarity``: the median traversal edge's length in frames over the median
    gap between the unit-length ``tokens`` it joins; 1.0 for a map without traversal edges (or identical tokens)."""
    along = [(int(s), int(t), float(w)) for s, t, w, kind in edges if kind == TRAVERSAL]
    if not along:
        return 1.0
    source, target, frames = (np.array(column) for column in zip(*along))
    gaps = 1.0 - (tokens[torch.as_tensor(source)] * tokens[torch.as_tensor(target)]).sum(dim=1).double().numpy()
    typical = float(np.median(gaps))
    return float(np.median(frames)) / typical if typical > 1e-9 else 1.0
