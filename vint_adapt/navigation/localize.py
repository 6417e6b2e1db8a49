"""Localising against a topological map with ViNT's distance head, and planning over it.

The rule follows the official single-path deployment (``navigate.py``), generalised from a chain to a graph:
the candidates are the nodes within ``radius`` hops of the last localised node (all nodes before the first
localisation), scored in one batch by the predicted temporal distance from the current context to each
node's image; the closest is the localised node. :func:`replay_localization` measures this offline on a
recorded drive that the map was not built from, against the recorded poses.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from vint_adapt.data.trajectory import Trajectory
from vint_adapt.geometry import wrap_angle
from vint_adapt.navigation.topomap import TopoMap


@dataclass
class Localization:
    """The localised node, its predicted distance (frames) and every candidate scored."""

    node: int
    distance: float
    candidates: np.ndarray
    distances: np.ndarray
    actions: torch.Tensor | None = None  # [candidates, H, 4 or 2]: the policy's output towards each candidate

    def towards(self, node: int) -> tuple[float, torch.Tensor] | None:
        """(predicted distance, the policy's normalised actions ``[1, H, 4 or 2]``) towards candidate ``node`` from
        this context (the same forward that scored it), or None when ``node`` was not a candidate."""
        where = np.flatnonzero(self.candidates == node)
        if self.actions is None or not len(where):
            return None
        return float(self.distances[where[0]]), self.actions[int(where[0])][None]


class Localizer:
    """Scores map nodes against the current context with a model's distance head (image goals)."""

    def __init__(self, model: torch.nn.Module, topomap: TopoMap, radius: int = 4, batch_size: int = 64) -> None:
        from vint_adapt.data.transforms import normalize_frames

        self.model = model.eval()
        self.topomap, self.radius, self.batch_size = topomap, int(radius), int(batch_size)
        self.graph = topomap.graph()  # for planning
        self.hops = self.graph.to_undirected(as_view=True)  # candidates within hops either way
        self.node_images = normalize_frames(torch.from_numpy(topomap.images).permute(0, 3, 1, 2).contiguous())
        # the plan being followed (graph.follow_plan): one list, shared by the copies scored_by makes
        self._plan: list[int] = []

    def scored_by(self, model: torch.nn.Module) -> "Localizer":
        """The same map, planning graph, node images and radius, its nodes scored by another distance model
        (e.g. :class:`~vint_adapt.navigation.pixel_distance.PixelDistance`): nothing is built again."""
        other = copy.copy(self)
        other.model = model.eval()
        return other

    def follow(self, path: list[int] | None) -> None:
        """Localise along ``path`` from now on (None or [] forgets it): see :meth:`candidates`. A path that starts
        on the plan followed so far keeps the ``radius`` nodes before its start, so the window reaches back."""
        path = list(path or [])
        start = self._plan.index(path[0]) if path and path[0] in self._plan else 0
        self._plan[:] = self._plan[max(0, start - self.radius):start] + path

    def candidates(self, around: int | None) -> np.ndarray:
        """The nodes within ``radius`` hops of ``around`` (every node when None); while a plan is followed
        (:meth:`follow`) and ``around`` lies on it, the nodes near ``around`` on the plan instead, so
        the branches a junction's entry leads to (alike, and a few metres apart) cannot pull the car off it: the
        ``radius`` nodes either side of ``around`` along the plan, as the official deployment's window along its
        chain."""
        import networkx as nx

        if around is None:
            return np.arange(len(self.topomap))
        if around in self._plan:
            at = self._plan.index(around)
            return np.array(self._plan[max(0, at - self.radius):at + self.radius + 1])
        near = nx.single_source_shortest_path_length(self.hops, around, cutoff=self.radius)
        return np.array(sorted(near))

    def distances(self, context: torch.Tensor | tuple[torch.Tensor, torch.Tensor], nodes: np.ndarray) -> np.ndarray:
        """Predicted frames from the current context to each node's image (:meth:`score`'s distances)."""
        return self.score(context, nodes)[0]

    def score(self, context: torch.Tensor | tuple[torch.Tensor, torch.Tensor], nodes: np.ndarray
              ) -> tuple[np.ndarray, torch.Tensor | None]:
        """(predicted frames ``[N]``, normalised actions ``[N, H, 4 or 2]``, None for a distance-only model) from
        the current context towards each node's image (:func:`score_goals`)."""
        return score_goals(self.model, context, self.node_images[torch.as_tensor(nodes)], self.batch_size)

    @torch.no_grad()
    def distances_from_nodes(self, goal: torch.Tensor) -> np.ndarray:
        """Predicted frames from every node to a uint8 goal image ``[1, 3, H, W]``, each node's own image as its
        whole context (as at an episode start): where on the map a goal image lies."""
        from vint_adapt.data.transforms import normalize_frames

        goal = normalize_frames(goal)
        frames = int(self.model.context_size) + 1
        out = []
        for start in range(0, len(self.node_images), self.batch_size):
            chunk = self.node_images[start:start + self.batch_size]
            out.append(self.model(chunk.repeat(1, frames, 1, 1), goal.expand(len(chunk), -1, -1, -1))[0].reshape(-1))
        return torch.cat(out).float().double().numpy()

    def reset(self) -> None:
        """Nothing to forget between episodes: the window rule keeps only the node its caller passes back."""

    def localize(self, context: torch.Tensor | tuple[torch.Tensor, torch.Tensor], around: int | None = None,
                 frames: int = 1) -> Localization:
        """The candidate node predicted nearest to the context (as :meth:`distances` takes it). ``frames`` (driven
        since the last call) is not needed by the window rule; the belief filter's call takes it too."""
        nodes = self.candidates(around)
        distances, actions = self.score(context, nodes)
        best = int(np.argmin(distances))
        return Localization(int(nodes[best]), float(distances[best]), nodes, distances, actions)


@torch.no_grad()
def score_goals(model: torch.nn.Module, context: torch.Tensor | tuple[torch.Tensor, torch.Tensor],
                goals: torch.Tensor, batch_size: int = 64) -> tuple[np.ndarray, torch.Tensor | None]:
    """(predicted frames ``[N]``, normalised actions ``[N, H, 4 or 2]``, None for a distance-only model) from the
    current context towards each of the normalised goal images ``goals [N, 3, H, W]``: one forward gives both, so
    a navigator driving to a candidate needs no second one.

    ``context``: the normalised stacked frames ``[1, 3(P+1), H, W]``, or their (observation tokens
    ``[1, P+1, D]``, current frame ``[1, 3, H, W]``) as :meth:`vint_adapt.inference.ViNTPolicy.observe` returns
    them. The context is the same for every goal: a ViNT's observation encoder sees its frames once (not once per
    goal), and only the goal pathway and the Transformer run per goal (equal to the plain forward). Any other
    distance model sees the stacked frames whole."""
    from vint_adapt.model.feature_cache import encode_observation_features

    tokens = context if isinstance(context, tuple) else None
    if tokens is None:
        shared = _context_features(model, context)
        if shared is not None:
            features, current = shared
            tokens = (encode_observation_features(model, features), current)
    dists, actions = [], []
    for start in range(0, len(goals), batch_size):
        chunk = goals[start:start + batch_size]
        if tokens is None:
            dist, act = model(context.expand(len(chunk), -1, -1, -1), chunk)
        else:
            observed, current = tokens
            goal_tokens = model.goal_token(current.expand(len(chunk), -1, -1, -1), chunk)
            dist, act = model.decode(torch.cat([observed.expand(len(chunk), -1, -1), goal_tokens], dim=1))
        dists.append(dist.float().reshape(-1))
        actions.append(act)
    # a distance-only model (no waypoints) gives None actions
    acts = None if any(a is None for a in actions) else torch.cat(actions).float()
    return torch.cat(dists).double().numpy(), acts


def _context_features(model: torch.nn.Module, obs_img: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor] | None:
    """(observation features ``[1, P+1, C]``, current frame ``[1, 3, H, W]``) of a ViNT's context, or None for
    any other distance model (which then sees the context whole)."""
    encoder = getattr(model, "obs_encoder", None)
    if encoder is None or not hasattr(model, "goal_token"):
        return None
    from vint_adapt.model.efficientnet import pooled_conv_features

    frames = obs_img.reshape(-1, 3, *obs_img.shape[-2:])  # oldest to current
    return pooled_conv_features(encoder, frames)[None], frames[-1:]


def plan(graph: Any, start: int, goal: int) -> list[int] | None:
    """The shortest path of nodes from ``start`` to ``goal`` in a map's ``networkx.DiGraph`` (``TopoMap.graph()``,
    built once, e.g. ``Localizer.graph``; edge weights in frames), or None if unreachable."""
    import networkx as nx

    try:
        return nx.shortest_path(graph, start, goal, weight="weight")
    except nx.NetworkXNoPath:
        return None


def next_subgoal(path: list[int], distance_to_closest: float, close_threshold: float = 3.0) -> int:
    """The official rule: drive to the localised node while it is farther than ``close_threshold`` frames,
    else to the node after it on the path (the goal itself once there)."""
    if distance_to_closest > close_threshold or len(path) == 1:
        return path[0]
    return path[1]


def replay_localization(localizer: Any, trajectory: Trajectory, every: int = 1) -> dict[str, Any]:
    """Localise each ``every``-th frame of a recorded drive with ``localizer`` (a :class:`Localizer`, windowed
    after the first, global, step, or a :class:`~vint_adapt.navigation.belief.BeliefLocalizer`) and compare the
    localised node's recorded pose with the drive's own (privileged, for measurement only).

    Returns the per-step trace (frame, node, error in metres, distance to the map) and its summary: median and
    90th-percentile error, the share of steps within 5 / 10 m and within 2 node spacings (issue 19's "within 2
    nodes", as navigation measures it), the same on the steps where the drive is on a road the map covers
    (:func:`map_distance`), and how often the estimate jumped back along the map's own traversal (the flicker
    users of the official deployment report).
    """
    from vint_adapt.data.transforms import frames_to_channels, normalize_frames

    context = int(localizer.model.context_size)
    pose = localizer.topomap.pose
    frames, nodes, errors, around = [], [], [], None
    localizer.reset()
    for f in range(context, len(trajectory), every):
        obs = normalize_frames(frames_to_channels(trajectory.frames[f - context:f + 1])[None])
        found = localizer.localize(obs, around, frames=every)
        around = found.node
        frames.append(f)
        nodes.append(found.node)
        errors.append(float(np.linalg.norm(pose[found.node, :2] - trajectory.position[f])))
    traversal, index = localizer.topomap.traversal[nodes], np.asarray(nodes)
    back = [(t0 == t1 and i1 < i0) for t0, t1, i0, i1 in zip(traversal, traversal[1:], index, index[1:])]
    off = map_distance(localizer.topomap, trajectory.position[frames], trajectory.yaw[frames])
    return {**_error_figures(np.asarray(errors), off, localizer.topomap),
            "backward_jumps": float(np.mean(back)) if back else 0.0,
            "trace": {"frame": frames, "node": nodes, "error_m": [round(e, 3) for e in errors],
                      "map_distance_m": [round(float(d), 3) for d in off]}}


def map_distance(topomap: TopoMap, position: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Metres from each pose (``position [S, 2]``, ``yaw [S]``) to the nearest map node heading the same way
    (within 90 degrees; inf when none): how far the car is from the roads the map covers. A drive of the town
    that leaves the mapped roads cannot be localised there by any rule, so the replay scores those steps apart."""
    pose = topomap.pose
    gap = np.linalg.norm(pose[None, :, :2] - np.asarray(position, dtype=float)[:, None], axis=-1)
    turn = np.abs(wrap_angle(pose[None, :, 2] - np.asarray(yaw, dtype=float)[:, None]))
    return np.where(turn < np.pi / 2, gap, np.inf).min(axis=1, initial=np.inf)


def pool_replays(replays: list[dict[str, Any]], topomap: TopoMap) -> dict[str, Any]:
    """The figures of several :func:`replay_localization` results pooled over every step (backward jumps: the
    mean over drives)."""
    error, off = (np.concatenate([replay["trace"][key] for replay in replays]) for key in ("error_m", "map_distance_m"))
    return {"drives": len(replays), **_error_figures(error, off, topomap),
            "backward_jumps": float(np.mean([replay["backward_jumps"] for replay in replays]))}


def _error_figures(error: np.ndarray, off_map: np.ndarray, topomap: TopoMap) -> dict[str, Any]:
    """Step count, median / 90th-percentile localisation error (m), the shares of steps within 5 / 10 m and
    within 2 of ``topomap``'s node spacings; the share of steps on the map (a node heading the same way within
    one node spacing, ``off_map`` being each step's :func:`map_distance`) and the within-2-nodes share and
    median error on those steps only (nan when none)."""
    from vint_adapt.navigation.topomap import node_spacing_m

    spacing = node_spacing_m(topomap)
    within = error <= 2 * spacing + 1e-6
    on = off_map <= spacing + 1e-6
    return {"steps": int(error.size), "median_error_m": float(np.median(error)),
            "p90_error_m": float(np.percentile(error, 90)), "within_5m": float((error <= 5).mean()),
            "within_10m": float((error <= 10).mean()), "within_2_nodes": float(within.mean()),
            "on_map": float(on.mean()), "on_map_within_2_nodes": float(within[on].mean()) if on.any() else float("nan"),
            "on_map_median_error_m": float(np.median(error[on])) if on.any() else float("nan")}
