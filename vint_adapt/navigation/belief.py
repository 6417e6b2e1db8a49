"""Tracking the car on a topological map with a discrete Bayes filter over its nodes (``graph.tracking=belief``).

The official rule (:class:`~vint_adapt.navigation.localize.Localizer`, ``graph.tracking=window``) keeps the best
of the nodes a few hops from the last localised one. Where places look alike (the top-down views of two
straights do), one wrong pick moves the window across the map and nothing brings it back; and a map whose
distance head added many shortcuts puts every node a few hops from every other, so the window is the whole map.
The filter keeps a belief over every node instead and moves it the way a car moves between two localisations:

- **predict**, once per frame driven: the car reaches the next node of its traversal with probability
  ``1 / node_every`` (nodes are ``node_every`` frames apart) or stays; a share ``jump`` of that moving mass
  follows the node's shortcut edges instead (where traversals meet: a car leaves the traversal it was matched
  to at a junction); ``floor`` of the whole belief is spread over every node, so a wrong belief can recover;
  while a plan is followed (:meth:`BeliefLocalizer.follow`, ``graph.follow_plan``) the car drives it, so at a
  plan node with several ways on a share ``plan_share`` of the moving mass takes the plan's next node (a lane
  map's junction otherwise splits it evenly between branches that look alike for their first metres);
- **update**: the ``candidates`` most believed nodes (every node at the first step, or when the caller is lost)
  are scored by the distance head in one batch; a scored node's likelihood is ``exp(-d / temperature)`` for its
  predicted distance ``d`` in frames, and every node not scored gets the likelihood of the worst scored one.

The localised node is the most believed scored node. Poses are never read.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vint_adapt.navigation.localize import Localization, Localizer
from vint_adapt.navigation.topomap import TRAVERSAL, TopoMap


class BeliefLocalizer:
    """A :class:`Localizer`'s distance head inside a Bayes filter over the map's nodes (module docstring); the
    same ``localize(context, around, frames)`` call as the window rule, with state kept between calls."""

    def __init__(self, localizer: Localizer, node_every: int, candidates: int = 16, temperature: float = 2.0,
                 jump: float = 0.1, floor: float = 1e-3, plan_share: float = 0.9) -> None:
        if (node_every < 1 or candidates < 1 or temperature <= 0 or not 0 <= jump <= 1 or not 0 <= floor < 1
                or not 0 <= plan_share <= 1):
            raise ValueError("belief tracking needs node_every >= 1, candidates >= 1, temperature > 0, jump in "
                             f"[0, 1], floor in [0, 1) and plan_share in [0, 1]; got {node_every}, {candidates}, "
                             f"{temperature}, {jump}, {floor}, {plan_share}")
        self.base, self.model = localizer, localizer.model
        self.topomap: TopoMap = localizer.topomap
        self.graph = localizer.graph  # for planning, as the window rule's
        self.candidates_per_step, self.temperature, self.floor = int(candidates), float(temperature), float(floor)
        self.map_moves = _transition(self.topomap, 1.0 / float(node_every), float(jump))
        self.moves, self.plan_share = self.map_moves, float(plan_share)  # the motion along a followed plan
        self.belief: np.ndarray | None = None
        self.prior: np.ndarray | None = None  # the belief the last update started from

    def reset(self) -> None:
        """Forget the belief and the plan (a new episode: the next call scores every node)."""
        self.belief = self.prior = None
        self.moves = self.map_moves

    def follow(self, path: list[int] | None) -> None:
        """The car drives ``path`` from now on (None or [] forgets it): the window rule's plan
        (:meth:`Localizer.follow`) and the filter's motion along it (module docstring)."""
        self.base.follow(path)
        self.moves = _along_plan(self.map_moves, list(path or []), self.plan_share)

    def predict(self, frames: int = 1) -> None:
        """Move the belief as ``frames`` frames of driving would (no-op before the first localisation)."""
        if self.belief is None:
            return
        sources, targets, shares = self.moves
        n = len(self.belief)
        for _ in range(max(int(frames), 0)):
            moved = np.zeros(n)
            np.add.at(moved, targets, self.belief[sources] * shares)
            self.belief = (1.0 - self.floor) * moved + self.floor / n

    def localize(self, context, around: int | None = None, frames: int = 1) -> Localization:
        """Predict ``frames`` frames ahead, score the most believed nodes (every node on the first call, or when
        ``around`` is None: the caller is lost), update, and return the most believed scored node. ``frames=0``
        scores the same moment again (a lost caller widening its search): that update replaces the last one
        rather than counting the same view twice."""
        n = len(self.topomap)
        first = self.belief is None
        if frames == 0 and self.prior is not None:
            self.belief = self.prior
        else:
            self.predict(frames)
        if first or around is None or self.candidates_per_step >= n:
            nodes = np.arange(n)
        else:  # the most believed nodes, in node order (argpartition leaves them unordered)
            nodes = np.sort(np.argpartition(-self.belief, self.candidates_per_step - 1)[:self.candidates_per_step])
        distances, actions = self.base.score(context, nodes)
        # work in log space, relative to the worst scored node: what every unscored node is given
        log_likelihood = np.full(n, -float(np.max(distances)) / self.temperature)
        log_likelihood[nodes] = -distances / self.temperature
        prior = np.full(n, 1.0 / n) if first else self.belief
        self.prior = prior
        posterior = np.log(np.maximum(prior, 1e-300)) + log_likelihood - log_likelihood.max()
        posterior = np.exp(posterior - posterior.max())
        self.belief = posterior / posterior.sum()
        best = int(np.argmax(self.belief[nodes]))
        return Localization(int(nodes[best]), float(distances[best]), nodes, distances, actions)


def _transition(topomap: TopoMap, move: float, jump: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The filter's one-frame motion as (source, target, share) arrays whose shares from each source sum to 1:
    stay ``1 - move``; to the traversal successor ``move * (1 - jump)``; ``move * jump`` shared among the
    shortcut successors. A node with successors of one kind only gives them all of ``move``; a node without
    any successor keeps its mass."""
    n = len(topomap)
    following: list[list[int]] = [[] for _ in range(n)]
    shortcuts: list[list[int]] = [[] for _ in range(n)]
    for source, target, _, kind in topomap.edges:
        (following if kind == TRAVERSAL else shortcuts)[int(source)].append(int(target))
    sources, targets, shares = [], [], []
    for i in range(n):
        if following[i] and shortcuts[i]:
            along, across = move * (1.0 - jump), move * jump
        else:
            along, across = (move if following[i] else 0.0), (move if shortcuts[i] else 0.0)
        moves = [(i, 1.0 - along - across)]
        moves += [(j, along / len(following[i])) for j in following[i]]
        moves += [(j, across / len(shortcuts[i])) for j in shortcuts[i]]
        for target, share in moves:
            sources.append(i), targets.append(target), shares.append(share)
    return np.asarray(sources), np.asarray(targets), np.asarray(shares, dtype=float)


def _along_plan(moves: tuple[np.ndarray, np.ndarray, np.ndarray], path: list[int], share: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``moves`` (:func:`_transition`) with the moving mass of each node of ``path`` that has several ways on
    mixed as ``share`` to the path's next node and ``1 - share`` as the map's shares; the map's own otherwise."""
    sources, targets, shares = moves
    shares = shares.copy()
    for here, ahead in zip(path, path[1:]):
        moving = (sources == here) & (targets != here)
        onto = moving & (targets == ahead)
        if moving.sum() < 2 or not onto.any():  # one way on, or the plan takes no edge of the map here
            continue
        mass = shares[moving].sum()
        shares[moving] *= 1.0 - share
        shares[onto] += share * mass
    return sources, targets, shares


def tracking_localizer(localizer: Localizer, tracking: str, node_every: int, candidates: int = 16,
                       temperature: float = 2.0, jump: float = 0.1, plan_share: float = 0.9
                       ) -> Localizer | BeliefLocalizer:
    """``graph.tracking``: the window rule's ``localizer`` itself (``window``) or it inside a
    :class:`BeliefLocalizer` (``belief``). ``node_every``: the map's frames between nodes (its own setting when
    it records one)."""
    from vint_adapt.config import LocalizationTracking

    if tracking not in tuple(LocalizationTracking):
        raise ValueError(f"graph.tracking must be one of {tuple(LocalizationTracking)}, got '{tracking}'")
    if tracking == LocalizationTracking.window:
        return localizer
    node_every = int(localizer.topomap.settings.get("node_every", node_every))
    return BeliefLocalizer(localizer, node_every, candidates, temperature, jump, plan_share=plan_share)


def belief_settings(graph: Any) -> dict[str, Any]:
    """The belief filter's keyword arguments from the ``graph`` config group (``graph.belief_*``)."""
    return {"candidates": int(graph.belief_candidates), "temperature": float(graph.belief_temperature),
            "jump": float(graph.belief_jump), "plan_share": float(graph.belief_plan_share)}
