"""Procedurally generated towns on highway-env's ``RoadNetwork``: configs, layout and route planning.

A town is an irregular grid of junctions joined by two-way roads (one lane each way, right-hand traffic).
Junctions with three or four arms offer a choice of left / right / straight; two-arm grid corners become bends;
some roads are S-bends made of circular arcs. Everything that distinguishes one town from another lives in a
:class:`TownConfig` (``conf/env/<name>.yaml``), never in code. Geometry is in highway-env's frame (y down).
"""

from __future__ import annotations

import dataclasses
import functools
import heapq
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from highway_env.road.lane import AbstractLane
from highway_env.road.road import LaneIndex

from vint_adapt.sim.roadnet import LINES_NONE, LINES_ROAD, PathTurtle, TownNetwork, reverse_path, sample_lane

CONF_DIR = Path(__file__).resolve().parents[2] / "conf" / "env"
ROLES = ("source", "target", "val", "test")
CAMERAS = ("topdown", "forward")  # vint_adapt.sim.camera: heading-up map crop, or a forward-facing view
COMMANDS = ("left", "right", "straight")
# arm name -> unit vector in highway-env's frame (y down, so "N" is -y); names match the world compass
ARMS: dict[str, tuple[int, int]] = {"E": (1, 0), "S": (0, 1), "W": (-1, 0), "N": (0, -1)}
OPPOSITE = {"E": "W", "W": "E", "N": "S", "S": "N"}

Color = tuple[int, int, int]


@dataclass(frozen=True)
class TownConfig:
    """Everything that defines a town: layout, geometry, appearance, the vehicle ("robot") and traffic."""

    name: str = "target"
    role: str = "target"  # source | target | val | test
    grid: tuple[int, int] = (3, 3)  # junctions along x and y
    block_length: float = 60.0  # mean distance between neighbouring junctions [m]
    block_jitter: float = 0.2  # relative spread of the individual block lengths
    drop_roads: float = 0.15  # fraction of grid roads removed (junctions keep two arms, non-corner ones three)
    lane_width: float = 3.5  # [m]
    turn_radius: float = 8.0  # right-turn radius at junctions [m]; left turns are one lane wider
    curvature: float = 0.3  # fraction of roads built as S-bends
    bend_angle: float = 0.5  # heading swing of an S-bend [rad]
    road_color: Color = (90, 90, 95)
    offroad_color: Color = (70, 120, 60)
    lane_line_color: Color = (235, 235, 235)  # road edges and stop lines
    centre_line_color: Color = (235, 235, 235)  # dashed line between the two directions
    texture: float = 10.0  # amplitude of the static grain on the ground (0 = flat colours)
    vehicle_color: Color = (40, 90, 200)
    ego_color: Color = (230, 230, 60)
    obstacle_color: Color = (200, 60, 50)
    cruise_speed: float = 8.0  # [m/s]
    max_lateral_accel: float = 2.5  # sets the speed through turns [m/s^2]
    camera: str = "topdown"  # CAMERAS
    camera_scale: float = 0.4  # metres per pixel of the top-down frame
    camera_height: float = 1.4  # [m] above the ground, of the forward camera
    traffic_vehicles: int = 4  # IDM vehicles
    parked_obstacles: int = 6  # parked cars on the shoulder
    offroad_limit: float | None = None  # |lateral offset| from the route lane that counts as off-road [m]
    layout_seed: int = 0

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise ValueError(f"town '{self.name}': role must be one of {ROLES}, got '{self.role}'")
        if self.camera not in CAMERAS:
            raise ValueError(f"town '{self.name}': camera must be one of {CAMERAS}, got '{self.camera}'")
        if min(self.grid) < 2:
            raise ValueError(f"town '{self.name}': grid must be at least 2x2, got {self.grid}")
        if self.turn_radius < self.lane_width / 2 + 1.0:
            raise ValueError(f"town '{self.name}': turn_radius {self.turn_radius} too small for lane width")

    @property
    def junction_half_size(self) -> float:
        """Distance from a junction centre to where its roads start [m]."""
        return self.turn_radius + self.lane_width / 2

    @property
    def lateral_limit(self) -> float:
        """The off-road threshold on |lateral offset from the route lane| [m]."""
        return self.lane_width if self.offroad_limit is None else float(self.offroad_limit)

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-friendly dict of the config (tuples become lists)."""
        return json.loads(json.dumps(dataclasses.asdict(self)))

    def fingerprint(self) -> str:
        """8 hex digits of the config's sha256: anything that changes the town (layout, look, camera) changes it."""
        import hashlib

        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()[:8]

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> TownConfig:
        """Build from a dict (e.g. a parsed YAML or Hydra node); unknown keys are an error, ``_*`` keys ignored."""
        values = {k: v for k, v in values.items() if not str(k).startswith("_")}
        known = {f.name: f for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - set(known))
        if unknown:
            raise ValueError(f"unknown town config keys {unknown}; known keys: {sorted(known)}")
        kwargs = {k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in values.items()}
        return cls(**kwargs)


def load_town_config(name_or_path: str | Path) -> TownConfig:
    """Load a town config by name (``conf/env/<name>.yaml``; ``<family>:<i>``, e.g. ``generated:3``, is source
    town ``i`` of a generated family, :mod:`vint_adapt.sim.town_generator`) or from a YAML file path."""
    import yaml

    from vint_adapt.sim.town_generator import generated_town, parse_generated

    names = parse_generated(str(name_or_path))
    if names is not None:
        if len(names.indices) != 1:
            raise ValueError(f"'{name_or_path}' names {len(names.indices)} towns; one town is needed here")
        return generated_town(names.indices[0], names.family)
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml"):
        path = CONF_DIR / f"{name_or_path}.yaml"
    if not path.is_file():
        available = sorted(p.stem for p in CONF_DIR.glob("*.yaml"))
        raise FileNotFoundError(f"no town config '{name_or_path}' ({path}); available: {available}")
    with open(path) as handle:
        values = yaml.safe_load(handle) or {}
    values = {k: v for k, v in values.items() if not str(k).startswith("_")}
    return TownConfig.from_dict(values)


# what makes a town's look (its ground-plane colours and grain), apart from its layout, vehicles and camera
LOOK_FIELDS = ("road_color", "offroad_color", "lane_line_color", "centre_line_color", "texture")


def with_look_of(town: TownConfig, other: TownConfig) -> TownConfig:
    """``town``'s layout drawn in ``other``'s look (:data:`LOOK_FIELDS`), named ``<town>_look_<other>``: tells
    what a policy's failure in ``town`` owes to its look rather than to its roads."""
    return dataclasses.replace(town, name=f"{town.name}_look_{other.name}",
                               **{key: getattr(other, key) for key in LOOK_FIELDS})


def resolve_town_config(town: TownConfig | str | Path | dict, camera: str | None = None) -> TownConfig:
    """Accept a config, a name / YAML path, or a dict (e.g. a Hydra ``env`` node converted to a container);
    ``camera`` (``data.camera``, a model's recorded camera) replaces the town's own when given."""
    if isinstance(town, TownConfig):
        config = town
    elif isinstance(town, dict):
        config = TownConfig.from_dict(town)
    else:
        config = load_town_config(town)
    return config if camera is None or camera == config.camera else dataclasses.replace(config, camera=camera)


@dataclass(frozen=True)
class LaneInfo:
    """What a lane is for: a road between junctions, or a connector through a junction."""

    kind: str  # "road" | "connector"
    junction: str | None = None  # junction name for connectors
    command: str | None = None  # left | right | straight, for connectors
    choice: bool = False  # the connector's junction offers more than one way on (three or four arms)


@dataclass
class Junction:
    """A grid node: its centre and the arms that have roads."""

    name: str
    center: np.ndarray
    arms: list[str]


@dataclass
class RoadPath:
    """Centre line of a two-way road between two junctions (for drawing)."""

    points: np.ndarray  # [N, 2] centre line (between the two directions)
    headings: np.ndarray  # [N]


class Town:
    """A built town: the highway-env network plus the geometry and labels routes and drawing need."""

    def __init__(self, config: TownConfig) -> None:
        self.config = config
        self.network = TownNetwork()
        self.lane_info: dict[LaneIndex, LaneInfo] = {}
        self.junctions: list[Junction] = []
        self.roads: list[RoadPath] = []
        self._build()
        self.network.build_index()
        self.lane_indices: list[LaneIndex] = list(self.lane_info)
        self.road_lanes: list[LaneIndex] = [i for i in self.lane_indices if self.lane_info[i].kind == "road"]
        self.successors: dict[LaneIndex, list[LaneIndex]] = {
            index: [(index[1], to, 0) for to in self.network.graph.get(index[1], {})] for index in self.lane_indices
        }
        self.bounds = self._bounds()

    # ----------------------------------------------------------------- layout
    def _build(self) -> None:
        cfg = self.config
        rng = np.random.default_rng(cfg.layout_seed)
        nx, ny = cfg.grid
        xs = np.concatenate([[0.0], np.cumsum(cfg.block_length * rng.uniform(1 - cfg.block_jitter,
                                                                               1 + cfg.block_jitter, nx - 1))])
        ys = np.concatenate([[0.0], np.cumsum(cfg.block_length * rng.uniform(1 - cfg.block_jitter,
                                                                               1 + cfg.block_jitter, ny - 1))])
        nodes = [(i, j) for j in range(ny) for i in range(nx)]
        edges = [((i, j), (i + 1, j)) for j in range(ny) for i in range(nx - 1)]
        edges += [((i, j), (i, j + 1)) for i in range(nx) for j in range(ny - 1)]
        edges = self._drop_edges(nodes, edges, rng)
        arms: dict[tuple[int, int], list[str]] = {n: [] for n in nodes}
        for a, b in edges:
            arm = "E" if b[0] > a[0] else "S"
            arms[a].append(arm)
            arms[b].append(OPPOSITE[arm])
        order = list(ARMS)
        for node in nodes:
            arms[node].sort(key=order.index)
            name = f"J{node[0]}_{node[1]}"
            self.junctions.append(Junction(name, np.array([xs[node[0]], ys[node[1]]]), arms[node]))
        centers = {(i, j): np.array([xs[i], ys[j]]) for (i, j) in nodes}
        curved = rng.random(len(edges)) < cfg.curvature
        signs = rng.choice([-1.0, 1.0], size=len(edges))
        for k, (a, b) in enumerate(edges):
            self._add_road(a, b, centers, bool(curved[k]), float(signs[k]))
        for junction in self.junctions:
            self._add_connectors(junction)

    def _drop_edges(self, nodes: list, edges: list, rng: np.random.Generator) -> list:
        target = int(round(self.config.drop_roads * len(edges)))
        kept = list(edges)
        for k in rng.permutation(len(edges)):
            if target == 0:
                break
            candidate = [e for e in kept if e != edges[k]]
            degree = {n: 0 for n in nodes}
            for a, b in candidate:
                degree[a] += 1
                degree[b] += 1
            nx, ny = self.config.grid
            interior_ok = all(degree[(i, j)] >= 3 for (i, j) in nodes if 0 < i < nx - 1 or 0 < j < ny - 1)
            if min(degree.values()) >= 2 and interior_ok and _connected(nodes, candidate):
                kept, target = candidate, target - 1
        return kept

    def _road_primitives(self, length: float, curved: bool, sign: float) -> list[tuple[str, float, float]]:
        theta = self.config.bend_angle
        if not curved or theta <= 0 or length < 20.0:
            return [("straight", length, 0.0)]
        bend = 0.8 * length
        radius = bend / (4 * np.sin(theta))
        lead = (length - bend) / 2
        return [("straight", lead, 0.0), ("arc", sign * theta, radius), ("arc", -2 * sign * theta, radius),
                ("arc", sign * theta, radius), ("straight", lead, 0.0)]

    def _add_road(self, a: tuple, b: tuple, centers: dict, curved: bool, sign: float) -> None:
        cfg = self.config
        s = cfg.junction_half_size
        arm = "E" if b[0] > a[0] else "S"
        u = np.array(ARMS[arm], dtype=np.float64)
        start, end = centers[a] + s * u, centers[b] - s * u
        length = float(np.linalg.norm(end - start))
        forward = self._road_primitives(length, curved, sign)
        name_a, name_b = f"J{a[0]}_{a[1]}", f"J{b[0]}_{b[1]}"
        heading = float(np.arctan2(u[1], u[0]))
        self._emit_path(f"{name_a}:{arm}:out", f"{name_b}:{OPPOSITE[arm]}:in", start, heading, forward)
        self._emit_path(f"{name_b}:{OPPOSITE[arm]}:out", f"{name_a}:{arm}:in", end, heading + np.pi,
                        reverse_path(forward))
        # centre line for drawing
        turtle = PathTurtle(start, heading, 0.0, cfg.lane_width, cfg.cruise_speed, cfg.max_lateral_accel, LINES_ROAD)
        points, headings = [], []
        for lane in self._walk(turtle, forward):
            ss = np.linspace(0.0, lane.length, max(2, int(np.ceil(lane.length / 0.5)) + 1))
            p, h, _ = sample_lane(lane, ss)
            points.append(p)
            headings.append(h)
        self.roads.append(RoadPath(np.concatenate(points), np.concatenate(headings)))

    @staticmethod
    def _walk(turtle: PathTurtle, primitives: list[tuple[str, float, float]]) -> list[AbstractLane]:
        return [turtle.straight(a) if kind == "straight" else turtle.arc(a, r) for kind, a, r in primitives]

    def _emit_path(self, first: str, last: str, start: np.ndarray, heading: float,
                   primitives: list[tuple[str, float, float]]) -> None:
        cfg = self.config
        turtle = PathTurtle(start, heading, cfg.lane_width / 2, cfg.lane_width, cfg.cruise_speed,
                            cfg.max_lateral_accel, LINES_ROAD)
        lanes = self._walk(turtle, primitives)
        names = [first] + [f"{first}~{k}" for k in range(1, len(lanes))] + [last]
        for k, lane in enumerate(lanes):
            self._add_lane(names[k], names[k + 1], lane, LaneInfo("road"))

    def _add_connectors(self, junction: Junction) -> None:
        cfg = self.config
        s, w = cfg.junction_half_size, cfg.lane_width
        choice = len(junction.arms) >= 3
        for arm_in in junction.arms:
            u_in = -np.array(ARMS[arm_in], dtype=np.float64)  # travel direction entering from that arm
            heading = float(np.arctan2(u_in[1], u_in[0]))
            start = junction.center - s * u_in + (w / 2) * np.array([-u_in[1], u_in[0]])
            for arm_out in junction.arms:
                if arm_out == arm_in:
                    continue  # no U-turns
                u_out = np.array(ARMS[arm_out], dtype=np.float64)
                cross = u_in[0] * u_out[1] - u_in[1] * u_out[0]  # > 0: right turn in highway-env's y-down frame
                turtle = PathTurtle(start, heading, 0.0, w, cfg.cruise_speed, cfg.max_lateral_accel, LINES_NONE)
                if abs(cross) < 0.5:
                    lane, command = turtle.straight(2 * s), "straight"
                elif cross > 0:
                    lane, command = turtle.arc(np.pi / 2, s - w / 2), "right"
                else:
                    lane, command = turtle.arc(-np.pi / 2, s + w / 2), "left"
                self._add_lane(f"{junction.name}:{arm_in}:in", f"{junction.name}:{arm_out}:out", lane,
                               LaneInfo("connector", junction.name, command, choice))

    def _add_lane(self, _from: str, _to: str, lane: AbstractLane, info: LaneInfo) -> None:
        self.network.add_lane(_from, _to, lane)
        self.lane_info[(_from, _to, len(self.network.graph[_from][_to]) - 1)] = info

    def _bounds(self) -> tuple[float, float, float, float]:
        centers = np.array([j.center for j in self.junctions])
        pad = self.config.junction_half_size + 2 * self.config.lane_width
        return (float(centers[:, 0].min() - pad), float(centers[:, 1].min() - pad),
                float(centers[:, 0].max() + pad), float(centers[:, 1].max() + pad))

    # ----------------------------------------------------------------- routes
    def lane(self, index: LaneIndex) -> AbstractLane:
        """The highway-env lane of ``index``."""
        return self.network.get_lane(index)

    def shortest_route(self, start: LaneIndex, goal: LaneIndex) -> list[LaneIndex]:
        """Shortest lane sequence (by length) from ``start`` to ``goal`` inclusive; [] if unreachable."""
        best = {start: 0.0}
        parent: dict[LaneIndex, LaneIndex] = {}
        heap = [(0.0, 0, start)]
        counter = 1  # tie-breaker: insertion order, never hash order
        while heap:
            cost, _, lane = heapq.heappop(heap)
            if lane == goal:
                route = [lane]
                while route[-1] != start:
                    route.append(parent[route[-1]])
                return route[::-1]
            if cost > best[lane]:
                continue
            for nxt in self.successors[lane]:
                new_cost = cost + self.lane(lane).length
                if new_cost < best.get(nxt, np.inf):
                    best[nxt], parent[nxt] = new_cost, lane
                    heapq.heappush(heap, (new_cost, counter, nxt))
                    counter += 1
        return []

    def route_length(self, route: list[LaneIndex]) -> float:
        """Total length of a lane sequence [m]."""
        return float(sum(self.lane(i).length for i in route))

    def random_route(self, rng: np.random.Generator, min_length: float = 150.0,
                     start: LaneIndex | None = None) -> list[LaneIndex]:
        """Shortest route from ``start`` (or a random road lane) to a random road lane at least ``min_length`` away."""
        for _ in range(200):
            first = start if start is not None else self.road_lanes[int(rng.integers(len(self.road_lanes)))]
            goal = self.road_lanes[int(rng.integers(len(self.road_lanes)))]
            if goal == first:
                continue
            route = self.shortest_route(first, goal)
            if route and self.route_length(route) >= min_length:
                return route
        raise RuntimeError(f"town '{self.config.name}' has no route of {min_length} m; make it bigger")

    def commands(self, route: list[LaneIndex]) -> list[str]:
        """Commands (left / right / straight) at the junctions of a route that offer a choice."""
        return [self.lane_info[i].command for i in route if self.lane_info[i].kind == "connector"
                and self.lane_info[i].choice]


def _connected(nodes: list, edges: list) -> bool:
    neighbours: dict[Any, list] = {n: [] for n in nodes}
    for a, b in edges:
        neighbours[a].append(b)
        neighbours[b].append(a)
    seen, stack = {nodes[0]}, [nodes[0]]
    while stack:
        for n in neighbours[stack.pop()]:
            if n not in seen:
                seen.add(n)
                stack.append(n)
    return len(seen) == len(nodes)


@functools.lru_cache(maxsize=8)
def get_town(config: TownConfig) -> Town:
    """Build (once per process and config) the town of ``config``."""
    return Town(config)
