"""The in-memory trajectory record shared by dataset readers, samplers and the driving domain."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class Trajectory:
    """One trajectory of the official ViNT dataset layout, loaded.

    ``frames`` may be a read-only memory map of the packed frame cache; samplers only index it.
    Positions and yaw are in the world frame of :mod:`vint_adapt.geometry` (metres, radians).
    """

    name: str
    frames: np.ndarray  # uint8 [T, H, W, 3]
    position: np.ndarray  # float64 [T, 2]
    yaw: np.ndarray  # float64 [T]
    metric_waypoint_spacing: float  # metres between consecutive frames at the dataset's nominal speed
    fps: float  # frames per second of the recording (4 Hz for ViNT)
    info: dict[str, Any] = field(default_factory=dict)  # extra metadata: route, commands, recovery windows

    def __len__(self) -> int:
        return int(self.position.shape[0])
