"""Exploring towards a far goal with no map of the route: proposed subgoals, grounded by ViNT, chosen by a
goal-directed heuristic (the paper's physical search; issue 19, item 6).

The car knows where its goal is (a position, as GPS gives it, and the goal image for the last stretch) but
has no traversal of the route. Each decision of :class:`ExplorationPolicy`:

1. **propose** candidate subgoal images (:class:`SubgoalProposer`; the shipped one, ``explore.proposer=bank``
   (:class:`ImageBank`), offers the frames of other traversals of the town that look most like the current
   frame; a diffusion model that imagines the views ahead would be another, registered with
   :func:`vint_adapt.registry.register_proposer` or a ``vint_adapt.proposers`` entry point);
2. **ground** each with ViNT: one forward from the current context to every candidate gives its temporal
   distance (frames) and the waypoints towards it; the candidate sits that far along the last waypoint's
   bearing (:func:`ground_candidates`);
3. **score** the reachable ones (predicted distance within ``reach_frames``) by the metres to drive there plus
   the straight-line metres from there to the goal (:func:`choose`), A*'s f = g + h, and drive to the best
   with ViNT until it is within ``close_threshold`` frames or ``decide_every`` steps have passed.

Within ``goal_radius_m`` of the goal position ViNT is given the goal image itself. As it drives, the car's own
frames become the nodes of a growing graph (every ``node_every`` steps, joined by traversal edges), saved after
the first episode in the ``task=topomap`` format (``explored_map/``), so a later ``task=navigate`` can drive it.
The car's own position (GPS) is read for the heuristic, as the paper's search reads it; poses elsewhere
(the bank's, the graph's) are kept for measurement and pictures only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch
import torch.nn.functional as F

from vint_adapt.geometry import from_robot_frame
from vint_adapt.navigation.navigate import ImageGoalDriver, route_goal
from vint_adapt.navigation.topomap import TopoMap, chain_map
from vint_adapt.registry import register_proposer


class SubgoalProposer(Protocol):
    """Where candidate subgoals come from: ``propose`` returns up to ``count`` uint8 images ``[K, H, W, 3]``
    for the car whose current camera frame is ``frame`` (uint8 ``[H, W, 3]``)."""

    def reset(self, env: Any) -> None:
        """A new episode starts in ``env``."""

    def propose(self, frame: np.ndarray, count: int) -> np.ndarray:
        """Candidate subgoal images for the car seeing ``frame``."""


class ImageBank:
    """Candidates from other traversals of the town: the ``count`` frames of ``bank`` (a :class:`TopoMap`: its
    images only; its poses only to leave the route out) that differ least from the current frame, each
    block-averaged over ``pool`` x ``pool`` pixels first (as :class:`~vint_adapt.navigation.pixel_distance.
    PixelDistance` compares them). With ``exclude_route_m`` > 0 every frame recorded within that many metres of
    the episode's route is left out: the car has never driven its route."""

    def __init__(self, bank: TopoMap, pool: int = 4, exclude_route_m: float = 0.0) -> None:
        if not len(bank):
            raise ValueError("the image bank (topomap=) has no nodes to propose as subgoals")
        self.bank, self.pool, self.exclude_route_m = bank, int(pool), float(exclude_route_m)
        self.pooled = self._pooled(bank.images)  # [N, 3 * h * w]
        self.allowed = np.ones(len(bank), bool)

    def _pooled(self, images: np.ndarray) -> torch.Tensor:
        frames = torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2).float() / 255.0
        return F.avg_pool2d(frames, self.pool, ceil_mode=True).flatten(1)

    def reset(self, env: Any) -> None:
        """Leave out the frames near this episode's route (``exclude_route_m``)."""
        self.allowed = np.ones(len(self.bank), bool)
        if self.exclude_route_m > 0:
            route = np.asarray(env.route_polyline())[:, :2]
            gaps = np.linalg.norm(self.bank.pose[:, None, :2] - route[None], axis=-1).min(axis=1)
            self.allowed = gaps > self.exclude_route_m
        if not self.allowed.any():
            raise ValueError(f"every frame of the image bank lies within {self.exclude_route_m} m of the route; "
                             "collect a longer bank (data.pool_hours) or lower explore.exclude_route_m")

    def propose(self, frame: np.ndarray, count: int) -> np.ndarray:
        """The ``count`` allowed bank frames most like ``frame`` (every allowed frame when ``count`` <= 0)."""
        allowed = np.flatnonzero(self.allowed)
        gaps = (self.pooled[allowed] - self._pooled(frame[None])).pow(2).mean(dim=1).numpy()
        order = allowed[np.argsort(gaps, kind="stable")]
        return self.bank.images[order if count <= 0 else order[:count]]


@register_proposer("bank")
def image_bank(bank: TopoMap | None, settings: Any) -> ImageBank:
    """``explore.proposer=bank``: the frames of ``topomap=`` (:class:`ImageBank`)."""
    if bank is None:
        raise ValueError("explore.proposer=bank needs topomap=<folder made by task=topomap>: its frames are the "
                         "candidate subgoals")
    return ImageBank(bank, exclude_route_m=float(settings.exclude_route_m))


def ground_candidates(distances: np.ndarray, actions: torch.Tensor, normalizer: float, metres_per_frame: float,
                      position: np.ndarray, yaw: float) -> np.ndarray:
    """World positions ``[K, 2]`` of candidates ViNT predicts ``distances`` frames away with normalised
    waypoints ``actions [K, H, >=2]`` towards them: along the last waypoint's bearing (robot frame, x forward,
    y left), ``distance x metres_per_frame`` metres from the car at ``position`` facing ``yaw``."""
    last = actions[:, -1, :2].double().numpy() * normalizer
    bearing = np.arctan2(last[:, 1], last[:, 0])
    reach = np.clip(np.asarray(distances, dtype=float), 0.0, None) * metres_per_frame
    local = np.stack([reach * np.cos(bearing), reach * np.sin(bearing)], axis=1)
    return from_robot_frame(local, np.asarray(position)[:2], yaw)


def choose(distances: np.ndarray, estimates: np.ndarray, goal_xy: np.ndarray, metres_per_frame: float,
           reach_frames: tuple[float, float], heuristic_weight: float = 1.0) -> tuple[int | None, np.ndarray]:
    """(index of the best reachable candidate or None, every candidate's score): the metres to drive to it
    plus ``heuristic_weight`` x its straight-line metres to the goal; a candidate predicted nearer than
    ``reach_frames[0]`` (already here) or farther than ``reach_frames[1]`` (not reachable) scores inf."""
    distances = np.asarray(distances, dtype=float)
    scores = distances * metres_per_frame + heuristic_weight * np.linalg.norm(estimates - goal_xy[None], axis=1)
    low, high = reach_frames
    scores = np.where((distances >= low) & (distances <= high), scores, np.inf)
    return (int(np.argmin(scores)) if np.isfinite(scores).any() else None), scores


class ExplorationPolicy(ImageGoalDriver):
    """A ViNT with image goals exploring towards its goal's position (module docstring)."""

    name = "explore"

    def __init__(self, model: torch.nn.Module, spec: Any, normalizer: float, cruise_speed: float, *,
                 proposer: SubgoalProposer, candidates: int = 16, decide_every: int = 8,
                 reach_frames: tuple[float, float] = (4.0, 16.0), close_threshold: float = 3.0,
                 goal_radius_m: float = 15.0, heuristic_weight: float = 1.0, node_every: int = 8,
                 **kwargs: Any) -> None:
        super().__init__(model, spec, normalizer, cruise_speed, **kwargs)
        if decide_every < 1 or node_every < 1:
            raise ValueError(f"explore.decide_every and graph.node_every must be >= 1, got {decide_every}, "
                             f"{node_every}")
        low, high = (float(v) for v in reach_frames)
        if not low < high:
            raise ValueError(f"explore.reach_frames must be [low, high] with low < high, got {reach_frames}")
        self.proposer, self.candidates, self.decide_every = proposer, int(candidates), int(decide_every)
        self.reach_frames, self.close_threshold = (low, high), float(close_threshold)
        self.goal_radius_m, self.heuristic_weight = float(goal_radius_m), float(heuristic_weight)
        self.node_every = int(node_every)
        self.episodes: list[dict[str, Any]] = []
        self.town_name: str | None = None

    def reset(self, env: Any) -> None:
        """The goal (its position and image at the route's end), a fresh proposer and an empty graph."""
        super().reset(env)
        self.proposer.reset(env)
        self.goal_xy, _, self.goal_image = route_goal(env)
        self.town_name = env.config.name
        self.subgoal: np.ndarray | None = None
        self.since_decision, self.steps, self.last_dist = 0, 0, None
        position, _ = env.ego_pose()
        self.episodes.append({"route_length": float(env.route.length), "goal_xy": self.goal_xy.tolist(),
                              "positions": [np.asarray(position)[:2]],
                              "decisions": [], "nodes": [], "node_pose": [], "last_hop_step": None})

    def plan(self, env: Any, obs: np.ndarray) -> np.ndarray:
        """Decide when due, drive to the chosen subgoal (the goal image near the goal), grow the graph."""
        trace = self.episodes[-1]
        position, yaw = env.ego_pose()
        trace["positions"].append(np.asarray(position)[:2])
        if self.steps % self.node_every == 0:
            trace["nodes"].append(np.asarray(obs).copy())
            trace["node_pose"].append([float(position[0]), float(position[1]), float(yaw)])
        self.steps += 1
        context = self.observe(obs)
        if np.linalg.norm(np.asarray(position)[:2] - self.goal_xy) <= self.goal_radius_m:
            if trace["last_hop_step"] is None:
                trace["last_hop_step"] = self.steps
            return self._drive(self.goal_image)
        reached = self.subgoal is not None and self.last_dist is not None and self.last_dist <= self.close_threshold
        if not trace["decisions"] or self.since_decision >= self.decide_every or reached:
            scored = self._decide(context, obs, position, yaw, trace)
            if scored is not None:
                return self._drive(self.subgoal, scored)
        else:
            self.since_decision += 1
        return self._drive(self.subgoal if self.subgoal is not None else self.goal_image)

    def _decide(self, context: Any, obs: np.ndarray, position: np.ndarray, yaw: float, trace: dict[str, Any]
                ) -> tuple[float, torch.Tensor] | None:
        """Propose, ground and choose a subgoal; returns (distance, actions) towards it from this very forward,
        or None when no candidate is reachable (the last subgoal, or else the goal image, stays the goal until the
        next decision, ``decide_every`` steps on)."""
        from vint_adapt.data.transforms import normalize_frames
        from vint_adapt.navigation.localize import score_goals

        images = self.proposer.propose(np.asarray(obs), self.candidates)
        goals = normalize_frames(torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2))
        distances, actions = score_goals(self.scorer, context, goals)
        if actions is None:
            raise ValueError("exploration grounds its candidates with the model's waypoints; this model has none")
        estimates = ground_candidates(distances, actions, self.normalizer, self.metres_per_frame, position, yaw)
        best, scores = choose(distances, estimates, self.goal_xy, self.metres_per_frame, self.reach_frames,
                              self.heuristic_weight)
        trace["decisions"].append({"step": self.steps, "position": [float(v) for v in np.asarray(position)[:2]],
                                   "candidates": int(len(images)),
                                   "reachable": int(np.isfinite(scores).sum()),
                                   "chosen_estimate": None if best is None else [float(v) for v in estimates[best]],
                                   "chosen_distance": None if best is None else float(distances[best])})
        self.since_decision = 0
        if best is None:
            if self.last_dist is not None and self.last_dist <= self.close_threshold:
                self.subgoal = None  # a subgoal already reached leads nowhere: the goal image until the next one
            return None
        self.subgoal = images[best]
        return float(distances[best]), actions[best][None]

    # -- measurement -----------------------------------------------------------------------------------------
    def explored_map(self, episode: int = 0) -> TopoMap:
        """The graph one episode grew: its frames every ``node_every`` steps, joined in order (poses recorded
        for measurement and pictures)."""
        trace = self.episodes[episode]
        images = np.stack(trace["nodes"]) if trace["nodes"] else np.zeros((0, 1, 1, 3), np.uint8)
        return chain_map(images, np.asarray(trace["node_pose"], dtype=float), self.node_every, self.town_name,
                         {"kind": "explored", "node_every": self.node_every})

    def figures(self, results: list[Any]) -> dict[str, Any]:
        """SPL (arrived x route length / max(route length, distance driven)), decisions and how many of their
        candidates were reachable, how close the chosen subgoals' estimated positions came to the goal's
        straight line, and the share of episodes that came within ``goal_radius_m`` of the goal."""
        from vint_adapt.navigation.navigate import success_weighted_path_length

        decisions, reachable, last_hop = [], [], []
        for episode in self.episodes:
            decisions.append(len(episode["decisions"]))
            reachable += [d["reachable"] / max(d["candidates"], 1) for d in episode["decisions"]]
            last_hop.append(episode["last_hop_step"] is not None)
        return {"proposer": type(self.proposer).__name__, "candidates": self.candidates,
                "spl": success_weighted_path_length(self.episodes, [r.arrived for r in results]),
                "decisions_per_episode": float(np.mean(decisions)) if decisions else float("nan"),
                "reachable_share": float(np.mean(reachable)) if reachable else float("nan"),
                "reached_goal_radius": float(np.mean(last_hop)) if last_hop else float("nan"),
                "explored_nodes": int(sum(len(e["nodes"]) for e in self.episodes))}

    def pictures(self, town: Any, out_dir: Any) -> dict[str, str]:
        """``explored_map/`` (the first episode's graph, ``task=topomap`` format) and ``exploration.png`` (that
        graph on the town, the driven path)."""
        from vint_adapt.navigation.pictures import map_picture
        from vint_adapt.navigation.topomap import save_topomap

        if not self.episodes:
            return {}
        graph = self.explored_map(0)
        folder = save_topomap(graph, Path(out_dir) / "explored_map")
        episode = self.episodes[0]
        drawn = {"positions": episode["positions"], "goal_xy": episode["goal_xy"],
                 "estimates": [d["chosen_estimate"] for d in episode["decisions"] if d["chosen_estimate"]]}
        picture = map_picture(town, graph, Path(out_dir) / "exploration.png", drawn,
                              title=f"{self.name}: episode 0; black driven, grey the graph it grew, blue the "
                                    "chosen subgoals as ViNT placed them, red the goal")
        return {"explored_map": str(folder), "exploration_png": str(picture)}


def exploration_policy(cfg: Any, town: Any, settings: Any, waypoint_spacing: int = 1
                       ) -> tuple[ExplorationPolicy, dict[str, Any]]:
    """``policy=explore``: the model of ``checkpoint=`` (image goals) exploring with the proposer of
    ``explore.proposer`` (``bank``: the frames of ``topomap=``, a ``task=topomap`` folder of the same town)."""
    from omegaconf import OmegaConf

    from vint_adapt.evaluation.runner import make_policy
    from vint_adapt.navigation.topomap import load_topomap
    from vint_adapt.registry import PROPOSERS

    checkpoint, folder = OmegaConf.select(cfg, "checkpoint"), OmegaConf.select(cfg, "topomap")
    explore = cfg.explore
    if not checkpoint:
        raise ValueError("policy=explore needs checkpoint=<run dir or model.pt> (a model with image goals)")
    build = PROPOSERS.get(str(explore.proposer))
    bank = load_topomap(folder) if folder else None
    if bank is not None and bank.town != town.name:
        raise ValueError(f"topomap={folder} holds frames of town '{bank.town}', but the evaluation drives "
                         f"'{town.name}' (env=); build one with task=topomap env={town.name}")
    policy, meta = make_policy(str(checkpoint), town, settings, waypoint_spacing, policy_class=ExplorationPolicy,
                               proposer=build(bank, explore), candidates=int(explore.candidates),
                               decide_every=int(explore.decide_every), reach_frames=tuple(explore.reach_frames),
                               close_threshold=float(cfg.graph.close_threshold),
                               goal_radius_m=float(explore.goal_radius_m),
                               heuristic_weight=float(explore.heuristic_weight), node_every=int(cfg.graph.node_every))
    if policy.goal != "image":
        raise ValueError(f"checkpoint={checkpoint} takes '{policy.goal}' goals; exploring with image subgoals "
                         "needs a model with image goals")
    return policy, {**meta, "topomap": str(folder) if folder else None}
