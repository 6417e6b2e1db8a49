"""Driving to a far image goal over a topological map: localise, plan, hand ViNT the next subgoal, re-plan.

Each control step of :class:`NavigationPolicy` (the paper's Algorithm 1 on a graph, the official
``navigate.py`` rule for the subgoal):

1. **localise** the current context among the map's nodes within ``radius`` hops of the last localised node
   (every node at the start, and again whenever the best candidate is farther than ``relocalize_above``
   frames: the car is lost), with ViNT's distance head (:class:`~vint_adapt.navigation.localize.Localizer`),
   with the frame's pixels choosing the node and the head its distance (:class:`PixelLocalizer`), or, as a
   privileged reference, with the car's pose (:class:`PoseLocalizer`);
2. **plan** the shortest path (edge weights in frames) from that node to the goal node;
3. **subgoal**: the localised node while it is farther than ``close_threshold`` frames, else the next node of
   the path; its image is ViNT's goal. The last hop uses the goal image itself.

The goal is an image: the frame the camera sees at the end of the episode's route. Its node is found once per
episode as ``graph.goal_localize`` says (default: as the car is localised): with the distance head (from each
node's image to the goal image), by the pixels, or by the route end's pose (``oracle``).
Modes: ``graph`` plans over every edge of a prior map of the town, shortcuts included; ``route`` is the
official single-path deployment (a chain of images recorded along this very route, :func:`route_chain`);
``direct`` gives the far goal image straight to ViNT (no map: the baseline the map must beat). Poses are read
for measurement only (which node is truly nearest, how far the car drove) and, in ``oracle`` mode, to
localise.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from vint_adapt.config import GraphLocalizer, NavigationMode
from vint_adapt.evaluation.goals import render_goal_frame
from vint_adapt.evaluation.runner import ModelPolicy
from vint_adapt.navigation.feature_distance import FeatureLocalizer
from vint_adapt.navigation.localize import Localization, Localizer, next_subgoal, plan
from vint_adapt.navigation.pixel_distance import PixelDistance
from vint_adapt.navigation.topomap import TopoMap, node_spacing_m

LOCALIZERS = tuple(GraphLocalizer)  # graph.localize
NAVIGATION_MODES = tuple(NavigationMode)  # graph.mode


def nearest_node(topomap: TopoMap, position: np.ndarray, yaw: float, nodes: np.ndarray | None = None) -> int:
    """The node (among ``nodes``, default all) nearest to a world pose whose heading is within 90 degrees of
    ``yaw`` (the same lane direction), else the nearest at all."""
    nodes = np.arange(len(topomap)) if nodes is None else np.asarray(nodes)
    gaps = np.linalg.norm(topomap.pose[nodes, :2] - np.asarray(position)[None, :2], axis=1)
    aligned = np.cos(topomap.pose[nodes, 2] - yaw) > 0
    if aligned.any():
        gaps = np.where(aligned, gaps, np.inf)
    return int(nodes[int(np.argmin(gaps))])


class PoseLocalizer:
    """The privileged reference: the candidate node nearest to the car's pose; the "predicted" distance to it
    is its gap in frames (metres / ``metres_per_frame``)."""

    def __init__(self, localizer: Localizer, metres_per_frame: float) -> None:
        self.base, self.metres_per_frame = localizer, float(metres_per_frame)

    def localize(self, position: np.ndarray, yaw: float, around: int | None) -> tuple[int, float]:
        """(node, distance in frames) for the car at ``position`` / ``yaw``."""
        node = nearest_node(self.base.topomap, position, yaw, self.base.candidates(around))
        gap = float(np.linalg.norm(self.base.topomap.pose[node, :2] - np.asarray(position)[:2]))
        return node, gap / self.metres_per_frame


class PixelLocalizer:
    """``graph.localize=pixels``: ``picker`` (a :class:`Localizer` over :class:`PixelDistance`, inside the tracking
    ``graph.tracking`` chose) picks the node whose image the current frame looks most like; ``base`` (the model's
    :class:`Localizer`) scores that node alone, so the distance the subgoal rule and the lost-car check read is in
    frames, and its waypoints drive there with no second forward. The same ``localize`` call as the others."""

    def __init__(self, picker: Any, base: Localizer) -> None:
        self.picker, self.base = picker, base

    def reset(self) -> None:
        """A new episode: the picker's tracking forgets its state."""
        self.picker.reset()

    def follow(self, path: list[int] | None) -> None:
        """The picker's tracking follows ``path`` (:meth:`Localizer.follow`)."""
        self.picker.follow(path)

    def localize(self, context: Any, around: int | None, frames: int = 1) -> Localization:
        """The picked node with the head's distance and actions towards it, from the context ``observe`` returned
        (a stepper's (tokens, current frame) or the stacked frames, whose last three channels are the current)."""
        current = context[1] if isinstance(context, tuple) else context[:, -3:]
        node = self.picker.localize(current, around, frames).node
        nodes = np.array([node])
        distances, actions = self.base.score(context, nodes)
        return Localization(node, float(distances[0]), nodes, distances, actions)


def route_goal(env: Any) -> tuple[np.ndarray, float, np.ndarray]:
    """The far goal of an episode: the world position ``[2]`` and yaw of its route's end, and the image the camera
    sees there (:func:`~vint_adapt.evaluation.goals.render_goal_frame`)."""
    from vint_adapt.geometry import sim_to_world

    end_sim, heading_sim = env.route.pose_at(float(env.route.length))
    end_world, end_yaw = sim_to_world(np.asarray(end_sim), float(heading_sim))
    return np.asarray(end_world)[:2], float(end_yaw), render_goal_frame(env, end_sim, heading_sim)


class ImageGoalDriver(ModelPolicy):
    """A :class:`ModelPolicy` with image goals that chooses its own goal image each step (a map's subgoal, an
    explorer's candidate): the distance a frame of travel covers, the model that scores many goals, and the
    policy step towards one image."""

    def __init__(self, model: torch.nn.Module, spec: Any, normalizer: float, cruise_speed: float,
                 **kwargs: Any) -> None:
        super().__init__(model, spec, normalizer, cruise_speed, **kwargs)
        self.metres_per_frame = float(cruise_speed) / self.policy_hz  # a frame's travel at cruise speed
        # the stepper's inference copy (fast kernels, folded BatchNorm) scores many goals too: same weights, faster
        self.scorer = self.stepper.model if self.stepper is not None else model

    def _drive(self, image: np.ndarray, scored: tuple[float, torch.Tensor] | None = None) -> np.ndarray:
        """Waypoints towards a goal image: ``scored``'s (distance, actions) when a forward from this context
        already scored this image, else a policy step; the distance is remembered as ``last_dist``."""
        from vint_adapt.evaluation.goals import batch_goal

        self.last_goal_frame = image
        if scored is None:
            dist, actions = self.decide(batch_goal(torch.from_numpy(np.ascontiguousarray(image)).permute(2, 0, 1)))
            scored = float(dist.reshape(-1)[0]), actions
        self.last_dist, actions = scored
        return actions[0, :, :2].double().numpy() * self.normalizer


class NavigationPolicy(ImageGoalDriver):
    """A ViNT with image goals driven over a :class:`TopoMap` (module docstring); ``figures()`` measures it."""

    name = "navigate"

    def __init__(self, model: torch.nn.Module, spec: Any, normalizer: float, cruise_speed: float, *,
                 topomap: TopoMap, mode: str = "graph", localize: str = "model", radius: int = 4,
                 close_threshold: float = 3.0, relocalize_above: float = 15.0, node_every: int = 8,
                 localize_every: int = 1, tracking: str = "window", belief: dict[str, Any] | None = None,
                 follow_plan: bool = False, goal_localize: str | None = None, **kwargs: Any) -> None:
        if mode not in NAVIGATION_MODES:
            raise ValueError(f"navigation mode must be one of {NAVIGATION_MODES}, got '{mode}'")
        goal_localize = localize if goal_localize is None else goal_localize
        for key, value in (("localize", localize), ("goal_localize", goal_localize)):
            if value not in LOCALIZERS:
                raise ValueError(f"graph.{key} must be one of {LOCALIZERS}, got '{value}'")
        super().__init__(model, spec, normalizer, cruise_speed, **kwargs)
        self.mode, self.localize_with, self.goal_localize_with = mode, localize, str(goal_localize)
        self.close_threshold, self.relocalize_above = float(close_threshold), float(relocalize_above)
        self.node_every, self.localize_every = int(node_every), int(localize_every)
        if self.localize_every < 1:
            raise ValueError(f"graph.localize_every must be >= 1, got {localize_every}")
        self.tracking, self.belief_options = str(tracking), dict(belief or {})  # graph.tracking, graph.belief_*
        self.follow_plan = bool(follow_plan)  # graph.follow_plan: localise along the plan (Localizer.follow)
        self._use_map(topomap, radius)
        track = ", belief tracking" if localize != "oracle" and self.tracking == "belief" else ""
        self.name = "navigate (direct)" if mode == "direct" else f"navigate ({mode}, {localize} localisation{track})"
        self.episodes: list[dict[str, Any]] = []

    # -- per episode ---------------------------------------------------------------------------------------
    def reset(self, env: Any) -> None:
        """Render the goal image at the route's end and find its node; start a new episode trace."""
        super().reset(env)
        end_world, end_yaw, self.goal_image = route_goal(env)
        position, _ = env.ego_pose()
        if self.mode == "direct":  # no map: nothing to localise or plan
            self.episodes.append({"route_length": float(env.route.length), "positions": [np.asarray(position)[:2]]})
            return
        if self.mode == "route":  # the official single-path deployment: a chain recorded along this very route
            self._use_map(route_chain(env, self.node_every, self.metres_per_frame), self.localizer.radius)
        self.tracker.reset()
        self.tracker.follow(None)  # a new episode follows no plan yet
        true_goal = nearest_node(self.topomap, end_world, float(end_yaw))
        if self.mode == "route":
            self.goal_node = len(self.topomap) - 1  # the recorded path ends at the goal
        else:
            self.goal_node = true_goal if self.goal_localize_with == "oracle" else self._goal_node_from_image()
        self.last_node: int | None = None
        self.last_distance, self.since_localized, self.path = 0.0, 0, [self.goal_node]
        self.episodes.append({"goal_node": self.goal_node, "true_goal_node": true_goal,
                              "goal_node_error_m": float(np.linalg.norm(self.topomap.pose[self.goal_node, :2]
                                                                        - np.asarray(end_world)[:2])),
                              "route_length": float(env.route.length), "positions": [np.asarray(position)[:2]],
                              "node": [], "true_node": [], "node_error_m": [], "subgoal": [], "path_nodes": [],
                              "localize_ms": [], "node_spacing_m": node_spacing_m(self.topomap)})

    def _use_map(self, topomap: TopoMap, radius: int) -> None:
        """Localise on ``topomap`` from now on: the window rule, the tracker ``graph.tracking`` makes of it (the
        window rule itself, or a belief filter) and the pose reference."""
        from vint_adapt.navigation.belief import tracking_localizer

        self.topomap = topomap
        self.localizer = Localizer(self.scorer, topomap, radius=radius)
        # what picks the car's node (graph.localize) and the goal's (graph.goal_localize): the head, or the pixels
        scorers = {GraphLocalizer.model: self.localizer}
        if GraphLocalizer.pixels in (self.localize_with, self.goal_localize_with):
            scorers[GraphLocalizer.pixels] = self.localizer.scored_by(PixelDistance(context_size=self.context - 1))
        if GraphLocalizer.features in (self.localize_with, self.goal_localize_with):
            # the tokens of the model the policy steps (the stepper's inference copy: those its context holds)
            scorers[GraphLocalizer.features] = FeatureLocalizer(self.localizer, self.scorer.encode_frames)
        self.node_scorer = scorers.get(self.localize_with, self.localizer)
        self.goal_scorer = scorers.get(self.goal_localize_with, self.localizer)
        self.tracker = tracking_localizer(self.node_scorer, self.tracking, self.node_every, **self.belief_options)
        if self.localize_with == GraphLocalizer.pixels:  # the head says how far the picked node is
            self.tracker = PixelLocalizer(self.tracker, self.localizer)
        self.pose_localizer = PoseLocalizer(self.localizer, self.metres_per_frame)

    def _goal_node_from_image(self) -> int:
        """The node the distance head (the pixels, with ``goal_localize=pixels``) finds nearest before the goal
        image."""
        goal = torch.from_numpy(np.ascontiguousarray(self.goal_image)).permute(2, 0, 1)[None]
        return int(np.argmin(self.goal_scorer.distances_from_nodes(goal)))

    # -- per step ------------------------------------------------------------------------------------------
    def plan(self, env: Any, obs: np.ndarray) -> np.ndarray:
        """Localise (every ``localize_every``-th step), plan and drive towards the next subgoal image (or the goal
        image in ``direct`` mode)."""
        trace = self.episodes[-1]
        position, yaw = env.ego_pose()
        trace["positions"].append(np.asarray(position)[:2])
        context = self.observe(obs)  # the new frame encoded once, for the localiser and the policy alike
        if self.mode == "direct":
            return self._drive(self.goal_image)
        found = None
        if self.last_node is None or self.since_localized + 1 >= self.localize_every:
            started = time.perf_counter()
            frames = self.since_localized + 1  # driven since the last localisation
            found = self._localize(context, position, yaw, self.last_node, frames)
            if self.last_node is not None and found[1] > self.relocalize_above:
                found = self._localize(context, position, yaw, None, 0)  # lost: search the whole map
            self.last_node, self.last_distance, self.since_localized = found[0], found[1], 0
            self.path = plan(self.localizer.graph, self.last_node, self.goal_node) or [self.last_node]
            if self.follow_plan:  # the window along the plan; the belief filter's motion too
                self.tracker.follow(self.path)
            trace.setdefault("first_plan", list(self.path))
            trace["localize_ms"].append(1000.0 * (time.perf_counter() - started))
        else:  # between localisations: the car has come one frame nearer the localised node per step
            self.since_localized += 1
        distance = self.last_distance - self.since_localized
        subgoal = next_subgoal(self.path, distance, self.close_threshold)
        trace["node"].append(self.last_node)
        trace["true_node"].append(nearest_node(self.topomap, position, yaw))
        xy = self.topomap.pose[:, :2]  # this episode's map (route mode makes one per episode)
        trace["node_error_m"].append(float(np.linalg.norm(xy[trace["node"][-1]] - xy[trace["true_node"][-1]])))
        trace["subgoal"].append(subgoal)
        trace["path_nodes"].append(len(self.path))
        if subgoal == self.goal_node:  # the last hop: the goal image itself
            return self._drive(self.goal_image)
        scored = found[2] if found is not None else None
        return self._drive(self.topomap.images[subgoal], None if scored is None else scored.towards(subgoal))

    def _localize(self, context: Any, position: np.ndarray, yaw: float, around: int | None, frames: int = 1
                  ) -> tuple[int, float, Any]:
        """(node, distance in frames, the model's :class:`Localization` or None) among the candidates around
        ``around`` (every node when None), from the context :meth:`observe` returned (or the pose, with
        ``localize=oracle``), ``frames`` driven since the last call (the belief filter moves by them)."""
        if self.localize_with == "oracle":
            return (*self.pose_localizer.localize(position, yaw, around), None)
        found = self.tracker.localize(context, around, frames)
        return found.node, found.distance, found

    # -- measurement -----------------------------------------------------------------------------------------
    def figures(self, results: list[Any]) -> dict[str, Any]:
        """Localisation and path figures of the evaluated episodes: the localised node within 2 node spacings
        (:func:`node_spacing_m`) of the truly nearest one (share of steps; between localisations, the last
        localised node) and the median distance between the two, the goal node (the share of episodes where it
        is the node truly nearest to the goal, and its distance from the goal), the localisation time, and the
        SPL (arrived x route length / max(route length, distance driven))."""
        arrived = [r.arrived for r in results]
        out: dict[str, Any] = {"mode": self.mode, "localize": self.localize_with,
                               "goal_localize": self.goal_localize_with, "tracking": self.tracking,
                               "nodes": len(self.topomap),
                               "localize_every": self.localize_every}
        if arrived:
            out["spl"] = success_weighted_path_length(self.episodes, arrived)
        if self.mode != "direct":
            out["goal_node_error_m"] = float(np.mean([e["goal_node_error_m"] for e in self.episodes]))
            out["goal_node_correct"] = float(np.mean([e["goal_node"] == e["true_goal_node"] for e in self.episodes]))
            # measured in metres on the recorded poses, not in hops of the map: a map whose distance head adds
            # spurious shortcuts puts every node a hop or two from every other, which would count as localised
            errors = np.array([m for e in self.episodes for m in e["node_error_m"]])
            limits = np.array([2 * e["node_spacing_m"] + 1e-6 for e in self.episodes for _ in e["node_error_m"]])
            ms = [m for e in self.episodes for m in e["localize_ms"]]
            within = errors <= limits
            out.update(localized_within_2_nodes=float(within.mean()) if len(errors) else float("nan"),
                       localization_error_m=float(np.median(errors)) if len(errors) else float("nan"),
                       localize_ms=float(np.median(ms)) if ms else float("nan"),
                       steps=len(errors), localizations=len(ms))
        return out

    def pictures(self, town: Any, out_dir: Any) -> dict[str, str]:
        """``navigation.png``: the map over the town with the first episode navigated on it (in ``route`` mode
        the last episode on its own route's chain: each episode records its own, and only the last is kept)."""
        if self.mode == "direct" or not self.episodes:
            return {}
        from vint_adapt.navigation.pictures import map_picture

        shown = len(self.episodes) - 1 if self.mode == "route" else 0  # the episode whose nodes self.topomap holds
        path = map_picture(town, self.topomap, Path(out_dir) / "navigation.png", self.episodes[shown],
                           title=f"{self.name}: episode {shown}; black driven, orange localised, green first plan")
        return {"navigation_png": str(path)}


def success_weighted_path_length(episodes: list[dict[str, Any]], arrived: list[Any]) -> float:
    """SPL over episodes (each a trace with ``route_length`` and the driven ``positions``): the mean of
    arrived x route length / max(route length, distance driven); nan for none."""
    spl = []
    for episode, done in zip(episodes, arrived):
        steps = np.diff(np.stack(episode["positions"]), axis=0)
        driven = float(np.linalg.norm(steps, axis=1).sum()) if len(steps) else 0.0
        spl.append(float(done) * episode["route_length"] / max(episode["route_length"], driven))
    return float(np.mean(spl)) if spl else float("nan")


def route_chain(env: Any, node_every: int, metres_per_frame: float) -> TopoMap:
    """A single-path map of the episode's route, as the official deployment records one by driving it: a node
    every ``node_every`` frames of arc (``node_every * metres_per_frame`` metres) with the camera's view from
    the lane centre there (no traffic), joined in order by traversal edges, the last node at the route's end."""
    from vint_adapt.geometry import sim_to_world
    from vint_adapt.navigation.topomap import chain_map

    length = float(env.route.length)
    arcs = np.append(np.arange(0.0, length, node_every * metres_per_frame), length)
    images, poses = [], []
    for s in arcs:
        sim_xy, heading = env.route.pose_at(float(s))
        images.append(render_goal_frame(env, sim_xy, heading))  # as recorded by a drive along the lane centre
        world_xy, yaw = sim_to_world(np.asarray(sim_xy), float(heading))
        poses.append([*np.asarray(world_xy)[:2], float(yaw)])
    return chain_map(np.stack(images), np.asarray(poses), node_every, env.config.name, {"kind": "route chain"})


def navigation_policy(cfg: Any, town: Any, settings: Any, waypoint_spacing: int = 1
                      ) -> tuple[NavigationPolicy, dict[str, Any]]:
    """``policy=navigate``: the model of ``checkpoint=`` (image goals) over the map of ``topomap=`` (a
    ``task=topomap`` folder of the same town), as ``graph.*`` says; returns (policy, summary meta)."""
    from omegaconf import OmegaConf

    from vint_adapt.evaluation.runner import make_policy
    from vint_adapt.navigation.belief import belief_settings
    from vint_adapt.navigation.topomap import load_topomap

    checkpoint, folder = OmegaConf.select(cfg, "checkpoint"), OmegaConf.select(cfg, "topomap")
    mode = str(cfg.graph.mode)
    if not checkpoint:
        raise ValueError("policy=navigate needs checkpoint=<run dir or model.pt> (a model with image goals)")
    if mode == "graph" and not folder:  # route mode records its own chain per episode; direct needs none
        raise ValueError("policy=navigate needs topomap=<folder made by task=topomap> (or graph.mode=direct: the "
                         "far goal image without a map)")
    topomap = load_topomap(folder) if folder and mode == "graph" else empty_map()
    if folder and mode == "graph" and topomap.town != town.name:
        raise ValueError(f"topomap={folder} maps town '{topomap.town}', but the evaluation drives '{town.name}' "
                         f"(env=); build one with task=topomap env={town.name}")
    policy, meta = make_policy(str(checkpoint), town, settings, waypoint_spacing, policy_class=NavigationPolicy,
                               topomap=topomap, mode=mode, localize=str(cfg.graph.localize),
                               radius=int(cfg.graph.radius), close_threshold=float(cfg.graph.close_threshold),
                               relocalize_above=float(cfg.graph.relocalize_above),
                               node_every=int(cfg.graph.node_every), localize_every=int(cfg.graph.localize_every),
                               tracking=str(cfg.graph.tracking), belief=belief_settings(cfg.graph),
                               follow_plan=bool(cfg.graph.follow_plan),
                               goal_localize=OmegaConf.select(cfg, "graph.goal_localize"))
    if policy.goal != "image":
        raise ValueError(f"checkpoint={checkpoint} takes '{policy.goal}' goals; navigating a map of image "
                         "nodes needs a model with image goals")
    return policy, {**meta, "topomap": str(folder) if folder else None}


def empty_map() -> TopoMap:
    """An empty map for ``graph.mode=direct`` (no localisation, no planning)."""
    return TopoMap(np.zeros((0, 1, 1, 3), np.uint8), np.zeros(0, int), np.zeros(0, int), np.zeros((0, 3)))
