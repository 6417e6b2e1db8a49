"""A planned route as a dense polyline: sampling, projection (progress, lateral offset) and junction spans.

Offsets are measured against the *route* lanes, never the nearest lane, so driving in the oncoming lane
counts as leaving the route. Internally everything is in highway-env's frame; the ``*_world`` accessors
convert through :func:`vint_adapt.geometry.sim_to_world`.
"""

from __future__ import annotations

import numpy as np
from highway_env.road.road import LaneIndex

from vint_adapt.geometry import sim_to_world, wrap_angle
from vint_adapt.sim.roadnet import sample_lane
from vint_adapt.sim.towns import Town

SPACING = 0.5  # metres between polyline samples
# what kind of road a route sample lies on (Route.piece): a straight road, a road's circular arc (an S-bend),
# or a connector lane through a junction (turning or straight on)
ROAD_PIECES = ("straight", "curve", "junction")


class Route:
    """A lane sequence of a town and its dense centre-line polyline."""

    def __init__(self, town: Town, lanes: list[LaneIndex]) -> None:
        if not lanes:
            raise ValueError("a route needs at least one lane")
        self.town = town
        self.lanes: list[LaneIndex] = []
        self.lane_start: list[float] = []  # arc length at which each lane starts
        self.length = 0.0
        # samples of the lanes so far, without the terminal point (which moves when the route is extended)
        self._body: list[tuple[np.ndarray, ...]] = []
        self._pieces: list[np.ndarray] = []
        self.extend(lanes)

    def extend(self, lanes: list[LaneIndex]) -> None:
        """Append lanes (the first must follow the current last lane)."""
        if self.lanes and lanes and lanes[0] not in self.town.successors[self.lanes[-1]]:
            raise ValueError(f"lane {lanes[0]} does not follow {self.lanes[-1]}")
        for index in lanes:
            lane = self.town.lane(index)
            local = np.arange(0.0, lane.length, SPACING)
            p, h, k = sample_lane(lane, local)
            self._pieces.append(self._piece_of(index, k))
            self.lanes.append(index)
            self.lane_start.append(self.length)
            self._body.append((p, self.length + local, h, k, np.full(local.shape, len(self.lanes) - 1)))
            self.length += float(lane.length)
        last = self.town.lane(self.lanes[-1])
        end_p, end_h, end_k = sample_lane(last, np.array([last.length]))
        terminal = (end_p, np.array([self.length]), end_h, end_k, np.array([len(self.lanes) - 1]))
        parts = list(zip(*(self._body + [terminal])))
        self.points = np.concatenate(parts[0])
        self.s = np.concatenate(parts[1])
        self.heading = np.unwrap(np.concatenate(parts[2]))
        self.curvature = np.concatenate(parts[3])
        self.lane_of_sample = np.concatenate(parts[4]).astype(np.int64)
        self.piece = np.concatenate([*self._pieces, self._pieces[-1][-1:]]).astype(np.int8)  # ROAD_PIECES index

    def _piece_of(self, index: LaneIndex, curvature: np.ndarray) -> np.ndarray:
        """:data:`ROAD_PIECES` index of each sample of lane ``index`` with the given sample curvatures."""
        if self.town.lane_info[index].kind == "connector":
            return np.full(curvature.shape, ROAD_PIECES.index("junction"))
        return np.where(np.abs(curvature) > 1e-6, ROAD_PIECES.index("curve"), ROAD_PIECES.index("straight"))

    # ------------------------------------------------------------- queries
    def project(self, position: np.ndarray, hint: int = 0, back: int = 20, ahead: int = 120) -> tuple[int, float, float]:
        """Project a highway-env position on the route near sample ``hint``.

        Returns (sample index, progress along the route [m], lateral offset [m], positive to the LEFT of the
        route direction as in the world / robot frames).
        """
        lo, hi = max(0, hint - back), min(len(self.s), hint + ahead)
        window = self.points[lo:hi]
        i = lo + int(np.argmin(np.sum((window - position) ** 2, axis=1)))
        j = min(i, len(self.s) - 2)
        a, b = self.points[j], self.points[j + 1]
        seg = b - a
        t = float(np.clip(np.dot(position - a, seg) / max(np.dot(seg, seg), 1e-12), -1.0, 2.0))
        if t < 0 and j > 0:
            j -= 1
            a, b = self.points[j], self.points[j + 1]
            seg = b - a
            t = float(np.clip(np.dot(position - a, seg) / max(np.dot(seg, seg), 1e-12), 0.0, 1.0))
        t = float(np.clip(t, 0.0, 1.0))
        foot = a + t * seg
        s = float(self.s[j] + t * (self.s[j + 1] - self.s[j]))
        h = float(self.heading[j])
        lateral_right = float(np.dot(position - foot, np.array([-np.sin(h), np.cos(h)])))
        return i, s, -lateral_right

    def pose_at(self, s: float) -> tuple[np.ndarray, float]:
        """highway-env position and heading at arc length ``s`` (clamped to the route)."""
        s = float(np.clip(s, 0.0, self.length))
        j = int(np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, len(self.s) - 2))
        t = (s - self.s[j]) / max(self.s[j + 1] - self.s[j], 1e-12)
        return self.points[j] + t * (self.points[j + 1] - self.points[j]), float(self.heading[j])

    def heading_error(self, heading: float, sample: int) -> float:
        """Heading minus route heading at ``sample`` (highway-env sign), wrapped."""
        return float(wrap_angle(heading - self.heading[sample]))

    def junction_spans(self) -> list[dict]:
        """Connector lanes along the route: command, whether it was a choice, and their [s_start, s_end)."""
        spans = []
        for k, index in enumerate(self.lanes):
            info = self.town.lane_info[index]
            if info.kind == "connector":
                start = self.lane_start[k]
                spans.append({"route_index": k, "junction": info.junction, "command": info.command,
                              "choice": info.choice, "s_start": start,
                              "s_end": start + float(self.town.lane(index).length)})
        return spans

    def points_world(self) -> np.ndarray:
        """The dense polyline ``[N, 2]`` in the world frame (x east, y north)."""
        return sim_to_world(self.points, self.heading)[0]

    def headings_world(self) -> np.ndarray:
        """Route headings ``[N]`` in the world frame (CCW yaw)."""
        return np.asarray(sim_to_world(self.points, self.heading)[1])
