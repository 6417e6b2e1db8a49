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

Aggregates (:class:`EvalMetrics`, torchmetrics ``MeanMetric`` per key): ``success``, ``in_lane``,
``collision_rate``, ``offroad_rate``, ``timeout_rate``, ``arrival_rate``, ``progress`` (means over episodes).
"""

from __future__ import annotations

import csv
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import torch
from torchmetrics.aggregation import MeanMetric

# aggregate key -> per-episode field it is the mean of
AGGREGATES: dict[str, str] = {
    "success": "success",
    "in_lane": "in_lane",
    "collision_rate": "collision",
    "offroad_rate": "off_road",
    "timeout_rate": "timeout",
    "arrival_rate": "arrived",
    "progress": "progress",
}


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
    mean_speed: float  # [m/s]
    mean_abs_offset: float  # [m] mean |lateral offset from the route lane|
    wall_s: float  # wall-clock seconds of the episode
    policy_ms: float  # mean wall ms per policy call (model forward, oracle lookup, ...)

    @classmethod
    def fields(cls) -> list[str]:
        """CSV column names, in order."""
        return [f.name for f in dataclasses.fields(cls)]


class EvalMetrics:
    """Aggregates :class:`EpisodeResult` rows with one torchmetrics ``MeanMetric`` per key of :data:`AGGREGATES`."""

    def __init__(self) -> None:
        self.metrics = {key: MeanMetric().set_dtype(torch.float64) for key in AGGREGATES}
        self.count = 0

    def update(self, result: EpisodeResult) -> None:
        """Add one episode."""
        for key, field in AGGREGATES.items():
            self.metrics[key].update(torch.tensor(float(getattr(result, field)), dtype=torch.float64))
        self.count += 1

    def compute(self) -> dict[str, float]:
        """Means over the episodes so far (NaN before the first one)."""
        if self.count == 0:
            return {key: float("nan") for key in AGGREGATES}
        return {key: float(metric.compute()) for key, metric in self.metrics.items()}

    def reset(self) -> None:
        """Forget all episodes."""
        for metric in self.metrics.values():
            metric.reset()
        self.count = 0


def aggregate(results: Iterable[EpisodeResult]) -> dict[str, float]:
    """Aggregate metrics of a list of episodes."""
    metrics = EvalMetrics()
    for result in results:
        metrics.update(result)
    return metrics.compute()


def write_episodes_csv(path: str | Path, results: Iterable[EpisodeResult]) -> Path:
    """Write the per-episode rows as CSV (header = :meth:`EpisodeResult.fields`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=EpisodeResult.fields())
        writer.writeheader()
        for result in results:
            writer.writerow(dataclasses.asdict(result))
    return path


def read_episodes_csv(path: str | Path) -> list[dict[str, str]]:
    """Read ``episodes.csv`` back as a list of string dicts (for tests and notebooks)."""
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))
