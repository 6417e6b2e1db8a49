"""highway-env road network with a spatial lane index, and the lane-geometry helpers towns are built from.

highway-env's ``RoadNetwork.get_closest_lane_index`` scans every lane, and every vehicle calls it on every
simulation step, so its cost grows with town size. :class:`TownNetwork` buckets lanes into a coarse grid
once, after the town is built, and only scans the lanes of the query's cell. All positions here are in
highway-env's frame (x right, y down); conversions to the world frame live in :mod:`vint_adapt.geometry`.
"""

from __future__ import annotations

import numpy as np
from highway_env.road.lane import AbstractLane, CircularLane, LineType, StraightLane
from highway_env.road.road import LaneIndex, Road, RoadNetwork


def direction(heading: float) -> np.ndarray:
    """Unit vector of a highway-env heading."""
    return np.array([np.cos(heading), np.sin(heading)])


def right_of(heading: float) -> np.ndarray:
    """Unit vector to the right of a highway-env heading (highway-env's positive lateral side)."""
    return np.array([-np.sin(heading), np.cos(heading)])


def sample_lane(lane: AbstractLane, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre-line points ``[N, 2]``, headings ``[N]`` and signed curvatures ``[N]`` of a lane at arc lengths ``s``.

    Curvature is positive for right turns (highway-env's positive heading change).
    """
    s = np.asarray(s, dtype=np.float64)
    if isinstance(lane, StraightLane):
        points = lane.start[None, :] + s[:, None] * lane.direction[None, :]
        return points, np.full(s.shape, lane.heading), np.zeros(s.shape)
    if isinstance(lane, CircularLane):
        phi = lane.direction * s / lane.radius + lane.start_phase
        points = lane.center[None, :] + lane.radius * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        heading = phi + np.pi / 2 * lane.direction
        return points, heading, np.full(s.shape, lane.direction / lane.radius)
    points = np.array([lane.position(float(v), 0.0) for v in s])
    heading = np.array([lane.heading_at(float(v)) for v in s])
    return points, heading, np.gradient(np.unwrap(heading), s) if len(s) > 1 else np.zeros(s.shape)


class PathTurtle:
    """Builds consecutive lanes along a path of straights and arcs, at a lateral offset from the path.

    The turtle walks the path centre line; each primitive emits a lane whose centre is ``offset`` metres to the
    right of the path, so the two directions of a road (offsets +w/2 travelling each way) stay concentric.
    """

    def __init__(self, position: np.ndarray, heading: float, offset: float, width: float, speed_limit: float,
                 max_lateral_accel: float, line_types: tuple[int, int]) -> None:
        self.position = np.asarray(position, dtype=np.float64)
        self.heading = float(heading)
        self.offset = offset
        self.width = width
        self.speed_limit = speed_limit
        self.max_lateral_accel = max_lateral_accel
        self.line_types = line_types

    def straight(self, length: float) -> StraightLane:
        """Emit a straight lane of ``length`` metres and advance."""
        r = right_of(self.heading)
        end = self.position + length * direction(self.heading)
        lane = StraightLane(self.position + self.offset * r, end + self.offset * r, width=self.width,
                            line_types=self.line_types, speed_limit=self.speed_limit)
        self.position = end
        return lane

    def arc(self, angle: float, radius: float) -> CircularLane:
        """Emit an arc turning by ``angle`` (positive = right turn in highway-env) of path radius ``radius``."""
        r = right_of(self.heading)
        if angle > 0:  # centre on the right; a right-side lane is the inner one
            center = self.position + radius * r
            lane_radius = radius - self.offset
            phase = self.heading - np.pi / 2
        else:
            center = self.position - radius * r
            lane_radius = radius + self.offset
            phase = self.heading + np.pi / 2
        limit = min(self.speed_limit, float(np.sqrt(self.max_lateral_accel * lane_radius)))
        lane = CircularLane(center, lane_radius, phase, phase + angle, clockwise=angle > 0, width=self.width,
                            line_types=self.line_types, speed_limit=limit)
        end_phase = phase + angle
        self.position = center + radius * direction(end_phase)
        self.heading = self.heading + angle
        return lane


def reverse_path(primitives: list[tuple[str, float, float]]) -> list[tuple[str, float, float]]:
    """The same path travelled backwards: primitives in reverse order, arc angles negated."""
    return [(kind, -angle if kind == "arc" else angle, radius) for kind, angle, radius in reversed(primitives)]


class TownNetwork(RoadNetwork):
    """A ``RoadNetwork`` whose closest-lane query only scans lanes near the query point.

    Call :meth:`build_index` once all lanes are added. Lanes are bucketed (in insertion order, so results are
    identical across processes) into square cells; a lane joins every cell within ``margin`` of its centre line.
    Queries outside every indexed cell fall back to the full scan.
    """

    def __init__(self) -> None:
        super().__init__()
        self._cells: dict[tuple[int, int], list[tuple[LaneIndex, AbstractLane]]] = {}
        self._cell_size = 10.0

    def build_index(self, cell_size: float = 10.0, margin: float = 5.0) -> None:
        """Bucket every lane into the grid cells within ``margin`` metres of its centre line."""
        self._cell_size = cell_size
        cells: dict[tuple[int, int], list[tuple[LaneIndex, AbstractLane]]] = {}
        for _from, to_dict in self.graph.items():
            for _to, lanes in to_dict.items():
                for _id, lane in enumerate(lanes):
                    s = np.linspace(0.0, lane.length, max(2, int(np.ceil(lane.length / 2.0)) + 1))
                    points, _, _ = sample_lane(lane, s)
                    lo = np.floor((points.min(axis=0) - margin) / cell_size).astype(int)
                    hi = np.floor((points.max(axis=0) + margin) / cell_size).astype(int)
                    for cx in range(lo[0], hi[0] + 1):
                        for cy in range(lo[1], hi[1] + 1):
                            centre = (np.array([cx, cy]) + 0.5) * cell_size
                            # keep the cell only if the lane passes within margin of it
                            if np.min(np.abs(points - centre).max(axis=1)) <= cell_size / 2 + margin:
                                cells.setdefault((cx, cy), []).append(((_from, _to, _id), lane))
        self._cells = cells

    def get_closest_lane_index(self, position: np.ndarray, heading: float | None = None) -> LaneIndex:
        """Closest lane to ``position`` (weighted by heading), scanning only the lanes of its grid cell."""
        key = (int(np.floor(position[0] / self._cell_size)), int(np.floor(position[1] / self._cell_size)))
        candidates = self._cells.get(key)
        if not candidates:
            return super().get_closest_lane_index(position, heading)
        best, best_distance = candidates[0][0], np.inf
        for index, lane in candidates:
            distance = lane.distance_with_heading(position, heading)
            if distance < best_distance:
                best, best_distance = index, distance
        return best


LINES_ROAD = (LineType.STRIPED, LineType.CONTINUOUS_LINE)
LINES_NONE = (LineType.NONE, LineType.NONE)


class TownRoad(Road):
    """A ``Road`` whose collision pass only tests pairs whose bounding circles can touch this step.

    highway-env's ``Road.step`` calls the (python-level) collision test for every vehicle against every other
    vehicle and object; a vectorised distance pre-filter leaves the same pairs, in the same order, to test.
    """

    def step(self, dt: float) -> None:
        """Step every vehicle's dynamics, then resolve collisions among nearby pairs."""
        for vehicle in self.vehicles:
            vehicle.step(dt)
        others = self.vehicles + self.objects
        if len(others) < 2:
            return
        positions = np.array([o.position for o in others])
        reach = np.array([o.diagonal / 2 + abs(o.speed) * dt for o in others])
        dist = np.sqrt(((positions[:, None, :] - positions[None, :, :]) ** 2).sum(-1))
        close = dist <= reach[:, None] + reach[None, :]
        n = len(self.vehicles)
        for i in range(n):
            for j in np.flatnonzero(close[i, i + 1:]) + i + 1:
                self.vehicles[i].handle_collisions(others[j], dt)
