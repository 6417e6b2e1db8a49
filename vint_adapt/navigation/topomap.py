"""A topological map of a town from recorded traversals: image nodes, traversal edges and shortcut edges.

Nodes are every ``node_every``-th frame of each traversal (a recorded trajectory). Two kinds of directed edge
join them (a car drives forwards only):

- ``traversal``: from each node to the next one of its traversal, weight ``node_every`` frames;
- ``shortcut``: from node ``i`` to a node ``j`` of another place in the recordings when the distance function
  predicts that ``j`` is reachable from ``i`` in fewer than ``shortcut_threshold`` frames; weight = that
  prediction. With ViNT's distance head (:class:`ViNTDistance`) these are the links the model believes in;
  :class:`PoseDistance` (privileged: the recorded poses) gives the map an oracle would build, for comparison.

``graph.source=lanes`` (:func:`lane_map`) maps the town from one traversal of every lane of its road network
instead, along each lane's centre with no traffic (as the official deployment records a route by driving it):
a node every ``node_every`` frames of travel, each lane's last node joined to the first nodes of the lanes that
follow it; the collected drives then only measure localisation.

Saved as a folder (:func:`save_topomap` / :func:`load_topomap`)::

    graph.json    {"format": "vint_adapt.topomap", "version": 1, "town": <name>, "settings": {...},
                   "nodes": [{"id", "traversal", "frame", "pose": [x, y, yaw]}, ...],
                   "edges": [{"source", "target", "weight", "kind"}, ...]}
    nodes/<id>.png  the frame the car saw at the node (the subgoal image given to ViNT)

Poses (world frame, metres and radians) are kept for evaluation and pictures only; navigation never reads them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import torch

from vint_adapt.config import GraphSource
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.geometry import wrap_angle

FORMAT = "vint_adapt.topomap"
VERSION = 1
GRAPH_FILE = "graph.json"
NODE_DIR = "nodes"
TRAVERSAL, SHORTCUT = "traversal", "shortcut"

# (source node ids, target node ids) -> predicted temporal distances in frames, one per pair
DistanceFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass
class TopoMap:
    """Nodes (images, traversal and frame of origin, evaluation-only poses) and weighted directed edges."""

    images: np.ndarray  # uint8 [N, H, W, 3]
    traversal: np.ndarray  # int [N]: which recorded trajectory the node comes from
    frame: np.ndarray  # int [N]: its frame index in that trajectory
    pose: np.ndarray  # float [N, 3]: x, y, yaw (evaluation only)
    edges: list[tuple[int, int, float, str]] = field(default_factory=list)  # (source, target, frames, kind)
    town: str | None = None
    settings: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.traversal.shape[0])

    def graph(self):
        """The map as a ``networkx.DiGraph`` (edge attribute ``weight`` in frames, ``kind``)."""
        import networkx as nx

        graph = nx.DiGraph()
        graph.add_nodes_from(range(len(self)))
        for source, target, weight, kind in self.edges:
            graph.add_edge(source, target, weight=float(weight), kind=kind)
        return graph

    def kind_counts(self) -> dict[str, int]:
        """Number of edges of each kind."""
        counts = {TRAVERSAL: 0, SHORTCUT: 0}
        for *_, kind in self.edges:
            counts[kind] += 1
        return counts


def chain_map(images: np.ndarray, pose: np.ndarray, node_every: int, town: str | None,
              settings: dict[str, Any]) -> TopoMap:
    """A single-traversal map: ``images`` (uint8 ``[N, H, W, 3]``) every ``node_every`` frames, recorded at
    ``pose`` (``[N, 3]``, evaluation only), joined in order by traversal edges of ``node_every`` frames."""
    count = len(images)
    edges = [(i, i + 1, float(node_every), TRAVERSAL) for i in range(count - 1)]
    return TopoMap(np.asarray(images), np.zeros(count, int), np.arange(count) * node_every,
                   np.asarray(pose, dtype=float).reshape(count, 3), edges, town=town, settings=settings)


def lane_map(town: Any, render: Callable[[np.ndarray, float], np.ndarray], spacing_m: float,
             metres_per_frame: float, settings: dict[str, Any] | None = None) -> TopoMap:
    """A map of ``town``'s road network driven once along every lane's centre (``graph.source=lanes``).

    Each lane gets ``max(1, round(length / spacing_m))`` evenly spaced nodes, the last at its end (a junction's
    entry is then one node, shared by the lanes leaving it), viewed by ``render(position_sim, heading_sim)``;
    traversal edges join consecutive nodes of a lane and a lane's last node to the first node of each lane that
    follows it, weighted by the arc between them in frames (metres / ``metres_per_frame``). A node's
    ``traversal`` is its lane's position in ``town.lane_indices``, its ``frame`` the frames of travel from the
    lane's start."""
    from vint_adapt.geometry import sim_to_world
    from vint_adapt.sim.roadnet import sample_lane

    if spacing_m <= 0 or metres_per_frame <= 0:
        raise ValueError(f"lane_map needs a positive node spacing and metres per frame, got {spacing_m} and "
                         f"{metres_per_frame}")
    images, traversal, frame, pose, edges = [], [], [], [], []
    first, last, step = {}, {}, {}  # per lane: its first and last node, the arc between its nodes
    for lane_number, index in enumerate(town.lane_indices):
        lane = town.lane(index)
        count = max(1, int(round(lane.length / spacing_m)))
        arcs = lane.length * np.arange(1, count + 1) / count
        first[index], last[index], step[index] = len(images), len(images) + count - 1, lane.length / count
        edges += [(i, i + 1, step[index] / metres_per_frame, TRAVERSAL) for i in range(first[index], last[index])]
        points_sim, headings_sim, _ = sample_lane(lane, arcs)
        images += [render(p, float(h)) for p, h in zip(points_sim, headings_sim)]
        world_xy, yaw = sim_to_world(points_sim, headings_sim)
        pose += np.column_stack([world_xy, yaw]).tolist()
        traversal += [lane_number] * count
        frame += np.round(arcs / metres_per_frame).astype(int).tolist()
    for index in town.lane_indices:
        for following in town.successors[index]:
            edges.append((last[index], first[following], step[following] / metres_per_frame, TRAVERSAL))
    settings = {"source": "lanes", "spacing_m": float(spacing_m), **(settings or {})}
    return TopoMap(np.stack(images), np.asarray(traversal), np.asarray(frame), np.asarray(pose, dtype=float),
                   edges, town.config.name, settings)


def node_spacing_m(topomap: TopoMap) -> float:
    """The map's node spacing in metres: the median length of its traversal edges between recorded poses (nan
    for a map without any)."""
    xy = topomap.pose[:, :2]
    lengths = [np.linalg.norm(xy[b] - xy[a]) for a, b, _, kind in topomap.edges if kind == TRAVERSAL]
    return float(np.median(lengths)) if lengths else float("nan")


def node_frames(trajectory: Trajectory, node_every: int, context_size: int) -> np.ndarray:
    """Frame indices of a traversal's nodes: every ``node_every``-th frame that has a full context behind it."""
    return np.arange(context_size, len(trajectory), node_every)


def map_nodes(trajectories: Sequence[Trajectory], node_every: int = 8, context_size: int = 5,
              town: str | None = None) -> TopoMap:
    """The nodes of ``trajectories`` (every ``node_every``-th frame with a full context) and their traversal edges."""
    if node_every < 1:
        raise ValueError(f"graph.node_every must be >= 1, got {node_every}")
    traversal, frame = [], []
    for t, trajectory in enumerate(trajectories):
        frames = node_frames(trajectory, node_every, context_size)
        traversal += [t] * len(frames)
        frame += frames.tolist()
    if not frame:
        raise ValueError("no trajectory is long enough for a node (every node needs its context frames)")
    traversal, frame = np.asarray(traversal), np.asarray(frame)
    images = np.stack([trajectories[t].frames[f] for t, f in zip(traversal, frame)])
    pose = np.array([[*trajectories[t].position[f], trajectories[t].yaw[f]] for t, f in zip(traversal, frame)])
    edges = [(i, i + 1, float(node_every), TRAVERSAL) for i in range(len(frame) - 1)
             if traversal[i] == traversal[i + 1]]
    settings = {"node_every": int(node_every), "context_size": int(context_size)}
    return TopoMap(images, traversal, frame, pose, edges, town, settings)


def add_shortcuts(topomap: TopoMap, distance: DistanceFn, threshold: float, batch_size: int = 256) -> int:
    """Add a shortcut edge for every ordered pair of nodes not yet joined whose predicted distance is below
    ``threshold`` frames (weight: the prediction). Returns how many were added."""
    unlinked = ~np.eye(len(topomap), dtype=bool)  # ordered pairs of distinct nodes not joined yet
    if topomap.edges:
        joined = np.array([(i, j) for i, j, *_ in topomap.edges])
        unlinked[joined[:, 0], joined[:, 1]] = False
    sources, targets = np.nonzero(unlinked)
    added = 0
    for start in range(0, len(sources), batch_size):
        s, t = sources[start:start + batch_size], targets[start:start + batch_size]
        predicted = np.asarray(distance(s, t), dtype=float)
        new = [(int(i), int(j), float(d), SHORTCUT) for i, j, d in zip(s, t, predicted) if d < threshold]
        topomap.edges += new
        added += len(new)
    topomap.settings["shortcut_threshold"] = float(threshold)
    return added


class PoseDistance:
    """Privileged distances from the recorded poses: the frames a car at ``metres_per_frame`` needs to reach a
    node ahead of it along its heading (within ``lateral_tolerance`` metres to the side and ``max_turn`` radians
    of heading change); infinite otherwise. The oracle's map, for comparison with the model's."""

    def __init__(self, pose: np.ndarray, metres_per_frame: float, lateral_tolerance: float = 2.0,
                 max_turn: float = 0.6) -> None:
        self.pose, self.step = np.asarray(pose, dtype=float), float(metres_per_frame)
        self.lateral, self.max_turn = float(lateral_tolerance), float(max_turn)

    def __call__(self, sources: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Predicted frames for each (source, target) pair."""
        a, b = self.pose[sources], self.pose[targets]
        delta = b[:, :2] - a[:, :2]
        ahead = delta[:, 0] * np.cos(a[:, 2]) + delta[:, 1] * np.sin(a[:, 2])
        side = -delta[:, 0] * np.sin(a[:, 2]) + delta[:, 1] * np.cos(a[:, 2])
        turn = np.abs(wrap_angle(b[:, 2] - a[:, 2]))
        reachable = (ahead > 0) & (np.abs(side) <= self.lateral) & (turn <= self.max_turn)
        return np.where(reachable, ahead / self.step, np.inf)


class ViNTDistance:
    """ViNT's distance head from a node's context (its frame and the ``context_size`` before it) to another
    node's image, batched through per-frame observation features computed once for every traversal."""

    def __init__(self, model: torch.nn.Module, trajectories: Sequence[Trajectory], traversal: np.ndarray,
                 frame: np.ndarray) -> None:
        from vint_adapt.model.feature_cache import compute_frame_features

        self.model = model.eval()
        self.context = int(model.context_size)
        self.trajectories, self.traversal, self.frame = trajectories, traversal, frame
        self.features = [compute_frame_features(model.obs_encoder, t.frames) for t in trajectories]

    @torch.no_grad()
    def __call__(self, sources: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Predicted frames from each source node's context to each target node's image."""
        from vint_adapt.data.transforms import normalize_frames
        from vint_adapt.model.feature_cache import forward_from_features

        features = torch.stack([self.features[self.traversal[i]][self.frame[i] - self.context:self.frame[i] + 1]
                                for i in sources])
        current = normalize_frames(self._images(sources))
        goal = normalize_frames(self._images(targets))
        distance, _ = forward_from_features(self.model, features, goal, current)
        return distance.reshape(-1).double().numpy()

    def _images(self, nodes: np.ndarray) -> torch.Tensor:
        frames = np.stack([self.trajectories[self.traversal[i]].frames[self.frame[i]] for i in nodes])
        return torch.from_numpy(frames).permute(0, 3, 1, 2).contiguous()


def save_topomap(topomap: TopoMap, folder: str | Path) -> Path:
    """Write ``graph.json`` and one PNG per node into ``folder`` (atomically, file by file; graph.json last)."""
    from PIL import Image

    from vint_adapt.atomic import save_image, write_json

    folder = Path(folder)
    for i, image in enumerate(topomap.images):
        save_image(Image.fromarray(image), folder / NODE_DIR / f"{i}.png")
    nodes = [{"id": i, "traversal": int(topomap.traversal[i]), "frame": int(topomap.frame[i]),
              "pose": [float(v) for v in topomap.pose[i]]} for i in range(len(topomap))]
    edges = [{"source": int(s), "target": int(t), "weight": float(w), "kind": k} for s, t, w, k in topomap.edges]
    write_json(folder / GRAPH_FILE, {"format": FORMAT, "version": VERSION, "town": topomap.town,
                                     "settings": topomap.settings, "nodes": nodes, "edges": edges}, indent=1)
    return folder


def load_topomap(folder: str | Path) -> TopoMap:
    """Read a map written by :func:`save_topomap`; a missing or foreign file is a clear error naming it."""
    from PIL import Image

    path = Path(folder) / GRAPH_FILE
    if not path.is_file():
        raise FileNotFoundError(f"no topological map at {folder} (expected {path}; make one with task=topomap)")
    data = json.loads(path.read_text())
    if data.get("format") != FORMAT or data.get("version") != VERSION:
        raise ValueError(f"{path}: not a version-{VERSION} {FORMAT} file")
    nodes = sorted(data["nodes"], key=lambda node: node["id"])
    images = np.stack([np.asarray(Image.open(Path(folder) / NODE_DIR / f"{node['id']}.png").convert("RGB"))
                       for node in nodes])
    return TopoMap(images, np.array([n["traversal"] for n in nodes]), np.array([n["frame"] for n in nodes]),
                   np.array([n["pose"] for n in nodes], dtype=float),
                   [(e["source"], e["target"], e["weight"], e["kind"]) for e in data["edges"]],
                   data.get("town"), data.get("settings") or {})


def topomap_from_config(cfg: Any, out_dir: str | Path) -> dict[str, Any]:
    """``task=topomap``: map ``env`` from its collected traversals into ``out_dir``; returns the summary."""
    import time

    from omegaconf import OmegaConf

    from vint_adapt.data.format import load_dataset
    from vint_adapt.datasets import ensure_town_dataset
    from vint_adapt.sim.towns import resolve_town_config

    started = time.time()
    town = resolve_town_config(OmegaConf.to_container(cfg.env, resolve=True))
    root = ensure_town_dataset(cfg.paths.cache_dir, town, cfg.data.pool_hours, cfg.data.collect_seed)
    from_lanes = cfg.graph.source == GraphSource.lanes
    model = _distance_model(cfg) if (cfg.graph.distance == "model" and not from_lanes) or cfg.checkpoint else None
    if from_lanes:  # one drive along every lane (no shortcuts: its edges already join every road)
        topomap = town_lane_map(town, int(cfg.graph.node_every))
        traversals = len(np.unique(topomap.traversal))
    else:  # the map is built from the collection's train split; its test split measures localisation
        trajectories = load_dataset(root, "train")
        traversals = len(trajectories)
        context = int(model.context_size) if model is not None else int(cfg.backbone.context_size)
        topomap = map_nodes(trajectories, cfg.graph.node_every, context, town.name)
        if cfg.graph.distance == "model":
            distance: DistanceFn = ViNTDistance(model, trajectories, topomap.traversal, topomap.frame)
        else:
            distance = PoseDistance(topomap.pose, metres_per_frame=float(trajectories[0].metric_waypoint_spacing))
        add_shortcuts(topomap, distance, cfg.graph.shortcut_threshold)
        topomap.settings["distance"] = cfg.graph.distance
    topomap.settings.update(checkpoint=cfg.checkpoint, dataset=str(root))
    save_topomap(topomap, out_dir)
    counts = topomap.kind_counts()
    summary = {"task": "topomap", "town": town.name, "nodes": len(topomap), "traversals": traversals,
               "traversal_edges": counts[TRAVERSAL], "shortcut_edges": counts[SHORTCUT],
               "source": cfg.graph.source, "distance": None if from_lanes else cfg.graph.distance,
               "checkpoint": cfg.checkpoint}
    held_out = load_dataset(root, "test") if model is not None else []  # drives no map was built from
    if held_out:
        summary["localization"] = _localization_figures(model, topomap, held_out, out_dir, cfg.graph)
    summary.update(seconds=time.time() - started, folder=str(out_dir))
    return summary


def town_lane_map(town_config: Any, node_every: int) -> TopoMap:
    """:func:`lane_map` of a town (its :class:`~vint_adapt.sim.towns.TownConfig`) with a node every ``node_every``
    frames of travel at the town's cruise speed, each node the view of the evaluation's camera there."""
    from vint_adapt.evaluation.goals import render_goal_frame
    from vint_adapt.evaluation.runner import DATA_FPS
    from vint_adapt.sim.env import TownEnv

    if node_every < 1:
        raise ValueError(f"graph.node_every must be >= 1, got {node_every}")
    env = TownEnv(town_config, traffic=False, max_steps=None)
    metres_per_frame = float(env.config.cruise_speed) / DATA_FPS
    return lane_map(env.town, lambda position, heading: render_goal_frame(env, position, heading),
                    node_every * metres_per_frame, metres_per_frame, {"node_every": int(node_every)})


def _localization_figures(model: torch.nn.Module, topomap: TopoMap, drives: Sequence[Trajectory],
                          out_dir: str | Path, graph: Any) -> dict[str, Any]:
    """Localisation of the model over ``drives`` the map was not built from, tracked as ``graph.tracking``
    says (``localization.json`` holds the per-step traces); the summary pools every step."""
    from vint_adapt.atomic import write_json
    from vint_adapt.navigation.belief import belief_settings, tracking_localizer
    from vint_adapt.navigation.localize import Localizer, pool_replays, replay_localization

    localizer = tracking_localizer(Localizer(model, topomap, radius=int(graph.radius)), str(graph.tracking),
                                   int(graph.node_every), **belief_settings(graph))
    replays = [replay_localization(localizer, drive, every=4) for drive in drives]  # once a second
    write_json(Path(out_dir) / "localization.json", {drive.name: replay for drive, replay in zip(drives, replays)},
               indent=1)
    return {**pool_replays(replays, topomap), "tracking": str(graph.tracking)}


def _distance_model(cfg: Any) -> torch.nn.Module:
    """The model whose distance head links the map: ``checkpoint=``, which must take image goals."""
    from vint_adapt.checkpoint import load_checkpoint
    from vint_adapt.evaluation.runner import resolve_checkpoint
    from vint_adapt.training.build import load_model

    if not cfg.checkpoint:
        raise ValueError("task=topomap with graph.distance=model needs checkpoint=<run dir or model.pt> (a model "
                         "with image goals), or graph.distance=oracle for the map the recorded poses give")
    path = resolve_checkpoint(cfg.checkpoint)
    goal = load_checkpoint(path).get("goal") or "image"
    if goal != "image":
        raise ValueError(f"checkpoint={cfg.checkpoint} takes '{goal}' goals; a topological map links image "
                         "nodes, so its model must take image goals (e.g. the pretrain or image_finetune recipes)")
    return load_model(path)
