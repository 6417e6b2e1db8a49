"""Closed-loop driving metrics: per-episode rows and their torchmetrics aggregation.

Per episode (:class:`EpisodeResult`, one CSV row):

* ``success``: fraction of the route completed before the first failure (a collision, or leaving the road:
  |lateral offset from the *route* lane| > the town's ``offroad_limit``, default one lane width). 1.0 when the
  car arrived (the env counts arrival 2 m before the route end). A time-out keeps the progress reached.
* ``arrived``: 1 if the route end was reached without a failure, else 0.
* ``in_lane``: fraction of the sampled time (every simulation step) that the whole car body was inside the
  route lane: ``|offset| + half the car's extent across the route <= lane_width / 2``. Against the ROUTE lane:
  the oncoming lane does not count.
* ``collision`` / ``off_road`` / ``timeout``: how the episode ended (``timeout``: max_steps reached with no
  arrival and no failure). ``failure`` names it: ``collision`` | ``off_road`` | ``timeout`` | ``""``.
* ``progress``: route progress fraction at the end of the episode (equals ``success`` except for arrivals,
  or when ``eval.stop_on_failure=false`` lets the car drive on after leaving the road).
* ``reroutes``: how often the route was planned again from a lane the car turned into (``eval.reroute``; 0
  otherwise). With it, progress is the first route's length minus the distance still to drive to the goal.

Aggregates (:class:`EvalMetrics`, torchmetrics ``MeanMetric`` per key): ``success``, ``in_lane``,
``collision_rate``, ``offroad_rate``, ``timeout_rate``, ``arrival_rate``, ``progress``, ``reroutes`` (means over
episodes),
and ``lane_kept_rate``: the paper's in-lane figure, the *fraction of episodes* whose car centre never left the
route lane (``lane_kept``), named apart from ``in_lane``, the fraction of *time* the whole body was inside.
``straight_steady_offset`` is the mean over episodes of ``|straight_offset_mean|``: the offset an episode holds
on straights, whichever side it is on, which the pooled signed ``straight_offset_mean`` averages away.

Where the lane is lost (:func:`lane_statistics`, per episode in ``episodes.csv`` and pooled over every
simulation step of every episode in ``summary.json``): the signed lateral offset from the route lane's centre
(``offset_mean``, positive = left of the route direction, the world / robot-frame sign), ``offset_abs_mean``,
``offset_abs_p95``, ``speed_mean``, ``in_lane`` (body) and ``centre_in_lane``, each also per road piece
(:data:`ROAD_PIECES`: ``straight`` road, ``curve`` = a road's circular arc, ``junction`` = a connector through a
junction, turning or not) as ``<piece>_<figure>``, with ``<piece>_share`` (its share of the driving time) and
``<piece>_loss_share`` (its share of the time the body was out of the lane). Where the road turns
(:data:`TURN_PIECES`), ``<piece>_outward_offset`` is the mean offset towards the outside of the turn (+ = wide,
- = cutting the corner), from the route curvature's sign at each sample: it tells a policy that under-steers
from one that cuts in, which the signed left/right mean averages away over left and right turns.
"""

from __future__ import annotations

import csv
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np
import torch
from torchmetrics.aggregation import MeanMetric

from vint_adapt.sim.route import ROAD_PIECES

# aggregate key -> per-episode field it is the mean of
AGGREGATES: dict[str, str] = {
    "success": "success",
    "in_lane": "in_lane",
    "centre_in_lane": "centre_in_lane",
    "collision_rate": "collision",
    "offroad_rate": "off_road",
    "timeout_rate": "timeout",
    "arrival_rate": "arrived",
    "progress": "progress",
    "lane_kept_rate": "lane_kept",
    "reroutes": "reroutes",
}
# aggregate key -> per-episode lane figure (``EpisodeResult.lane``) whose magnitude it averages over the episodes
# that have it. A policy that cannot see its place in the lane keeps whatever offset it has, either side
# (results/README.md, session 13); the pooled signed mean hides that.
STEADY_AGGREGATES: dict[str, str] = {"straight_steady_offset": "straight_offset_mean"}
LANE_FIGURES = ("offset_mean", "offset_abs_mean", "offset_abs_p95", "in_lane", "centre_in_lane", "speed_mean")
PIECE_FIGURES = (*LANE_FIGURES, "share", "loss_share")
TURN_PIECES = ("curve", "junction")  # pieces that turn: they get <piece>_outward_offset
# every key lane_statistics returns, in order (the lane columns of episodes.csv, summary.json and the table)
LANE_KEYS = (*LANE_FIGURES[:3], "speed_mean",
             *(f"{piece}_{figure}" for piece in ROAD_PIECES for figure in PIECE_FIGURES),
             *(f"{piece}_outward_offset" for piece in TURN_PIECES))


def lane_statistics(offset: np.ndarray, body_in: np.ndarray, centre_in: np.ndarray, piece: np.ndarray,
                    speed: np.ndarray, curvature: np.ndarray | None = None) -> dict[str, float]:
    """Where the lane is lost, from per-sample arrays (module docstring): :data:`LANE_KEYS` -> value.

    ``offset`` signed [m] (+ = left), ``body_in`` / ``centre_in`` bool, ``piece`` an index into
    :data:`ROAD_PIECES`, ``speed`` [m/s], ``curvature`` the route's [1/m] (+ = turning left; None, as in files
    written before it was recorded, leaves the outward figures NaN). A piece never driven gets NaN figures and
    share 0.
    """
    offset, piece, speed = np.asarray(offset, np.float64), np.asarray(piece), np.asarray(speed, np.float64)
    body_in, centre_in = np.asarray(body_in, bool), np.asarray(centre_in, bool)

    def figures(mask: np.ndarray) -> dict[str, float]:
        if not mask.any():
            return dict.fromkeys(LANE_FIGURES, float("nan"))
        magnitude = np.abs(offset[mask])
        return {"offset_mean": float(offset[mask].mean()), "offset_abs_mean": float(magnitude.mean()),
                "offset_abs_p95": float(np.percentile(magnitude, 95)), "in_lane": float(body_in[mask].mean()),
                "centre_in_lane": float(centre_in[mask].mean()), "speed_mean": float(speed[mask].mean())}

    total, lost = max(offset.size, 1), int((~body_in).sum())
    stats = {key: value for key, value in figures(np.ones(offset.shape, bool)).items() if key in LANE_KEYS}
    for k, name in enumerate(ROAD_PIECES):
        mask = piece == k
        stats.update({f"{name}_{key}": value for key, value in figures(mask).items()})
        stats[f"{name}_share"] = float(mask.sum() / total)
        stats[f"{name}_loss_share"] = float((mask & ~body_in).sum() / lost) if lost else 0.0
    kappa = np.zeros(offset.shape) if curvature is None else np.asarray(curvature, np.float64)
    turn = np.where(np.abs(kappa) > 1e-6, np.sign(kappa), 0.0)
    outward = -turn * offset  # a left turn's outside is its right (offset < 0)
    for name in TURN_PIECES:
        mask = (piece == ROAD_PIECES.index(name)) & (turn != 0)
        stats[f"{name}_outward_offset"] = float(outward[mask].mean()) if mask.any() else float("nan")
    return {key: stats[key] for key in LANE_KEYS}


@dataclass
class LaneSamples:
    """Per-simulation-step lane state of one episode (what :func:`lane_statistics` and the pictures read)."""

    progress: list[float] = dataclasses.field(default_factory=list)  # [m] along the route
    offset: list[float] = dataclasses.field(default_factory=list)  # [m], + = left of the route
    body_in: list[bool] = dataclasses.field(default_factory=list)
    centre_in: list[bool] = dataclasses.field(default_factory=list)
    piece: list[int] = dataclasses.field(default_factory=list)  # index into ROAD_PIECES
    speed: list[float] = dataclasses.field(default_factory=list)  # [m/s]
    curvature: list[float] = dataclasses.field(default_factory=list)  # [1/m] of the route, + = turning left

    def arrays(self) -> dict[str, np.ndarray]:
        """The samples as numpy arrays (float32 / bool / int8), keyed by field name."""
        return {"progress": np.asarray(self.progress, np.float32), "offset": np.asarray(self.offset, np.float32),
                "body_in": np.asarray(self.body_in, bool), "centre_in": np.asarray(self.centre_in, bool),
                "piece": np.asarray(self.piece, np.int8), "speed": np.asarray(self.speed, np.float32),
                "curvature": np.asarray(self.curvature, np.float32)}

    def statistics(self) -> dict[str, float]:
        """:func:`lane_statistics` of these samples."""
        a = self.arrays()
        return lane_statistics(a["offset"], a["body_in"], a["centre_in"], a["piece"], a["speed"], a["curvature"])


@dataclass
class EpisodeResult:
    """One evaluated episode (a CSV row of ``episodes.csv``)."""

    episode: int
    seed: int
    route_length: float  # [m]
    success: float  # progress fraction until the first failure (1.0 if arrived)
    arrived: int
    collision: int
    off_road: int
    timeout: int
    failure: str  # collision | off_road | timeout | ""
    in_lane: float  # fraction of time the car body is inside the route lane
    centre_in_lane: float  # fraction of time the car centre is inside the route lane (env's in_lane)
    progress: float  # progress fraction at the end
    progress_m: float  # [m] at the end
    failure_progress_m: float  # [m] at the first failure (= progress_m when none)
    steps: int  # policy steps
    sim_time: float  # [s]
    wall_s: float  # wall-clock seconds of the episode
    policy_ms: float  # median wall ms per policy call (model forward, oracle lookup, ...)
    lane_kept: int  # 1 if the car centre never left the route lane (the paper's per-trajectory in-lane)
    reroutes: int = 0  # routes planned again after a turn off the route (eval.reroute)
    lane: dict = dataclasses.field(default_factory=dict)  # lane_statistics(): LANE_KEYS columns of the CSV

    @classmethod
    def fields(cls) -> list[str]:
        """CSV column names, in order (the ``lane`` dict is flattened into :data:`LANE_KEYS` columns)."""
        return [f.name for f in dataclasses.fields(cls) if f.name != "lane"] + list(LANE_KEYS)

    def row(self) -> dict:
        """The CSV row: the fields with the ``lane`` statistics flattened."""
        values = dataclasses.asdict(self)
        return {**{k: v for k, v in values.items() if k != "lane"}, **{k: self.lane.get(k) for k in LANE_KEYS}}


class EvalMetrics:
    """Aggregates :class:`EpisodeResult` rows with one torchmetrics ``MeanMetric`` per key of :data:`AGGREGATES`
    and of :data:`STEADY_AGGREGATES`."""

    def __init__(self) -> None:
        self.metrics = {key: MeanMetric().set_dtype(torch.float64) for key in (*AGGREGATES, *STEADY_AGGREGATES)}
        self.counts = dict.fromkeys(self.metrics, 0)

    def _add(self, key: str, value: float) -> None:
        self.metrics[key].update(torch.tensor(value, dtype=torch.float64))
        self.counts[key] += 1

    def update(self, result: EpisodeResult) -> None:
        """Add one episode."""
        for key, field in AGGREGATES.items():
            self._add(key, float(getattr(result, field)))
        for key, field in STEADY_AGGREGATES.items():
            value = result.lane.get(field)
            if value is not None and np.isfinite(value):  # an episode with no straight has no figure
                self._add(key, abs(float(value)))

    def compute(self) -> dict[str, float]:
        """Means over the episodes so far (NaN for a key no episode has yet)."""
        return {key: float(metric.compute()) if self.counts[key] else float("nan")
                for key, metric in self.metrics.items()}

    def reset(self) -> None:
        """Forget all episodes."""
        for metric in self.metrics.values():
            metric.reset()
        self.counts = dict.fromkeys(self.metrics, 0)


def aggregate(results: Iterable[EpisodeResult]) -> dict[str, float]:
    """Aggregate metrics of a list of episodes."""
    metrics = EvalMetrics()
    for result in results:
        metrics.update(result)
    return metrics.compute()


def write_episodes_csv(path: str | Path, results: Iterable[EpisodeResult]) -> Path:
    """Write the per-episode rows as CSV (header = :meth:`EpisodeResult.fields`)."""
    from vint_adapt.atomic import atomic_write

    path = Path(path)
    with atomic_write(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=EpisodeResult.fields())
        writer.writeheader()
        for result in results:
            writer.writerow(result.row())
    return path


def read_episodes_csv(path: str | Path) -> list[dict[str, str]]:
    """Read ``episodes.csv`` back as a list of string dicts (for tests and notebooks)."""
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))
