"""Egocentric RGB camera: heading-up crops of the rasterised town map, with vehicles drawn as rectangles.

The static map is rasterised once at ``camera_scale / SUPERSAMPLE`` metres per pixel; each frame gathers a
precomputed grid of sample offsets, rotated to the ego heading, from it (nearest neighbour) and averages
``SUPERSAMPLE x SUPERSAMPLE`` samples per output pixel, which anti-aliases thin lane lines. The ego sits in
the lower part of the frame looking up.
"""

from __future__ import annotations

from typing import Iterable

import numpy as np

from vint_adapt.sim.raster import MapRaster, rasterize
from vint_adapt.sim.towns import Town

SUPERSAMPLE = 2
EGO_ROW_FRACTION = 0.78  # the ego's row, as a fraction of the frame height from the top


class EgoCamera:
    """Renders ``uint8 [H, W, 3]`` heading-up frames of a town (highway-env frame in, pixels out)."""

    def __init__(self, town: Town, image_size: tuple[int, int] = (64, 85), scale: float | None = None,
                 raster: MapRaster | None = None) -> None:
        self.town = town
        self.height, self.width = int(image_size[0]), int(image_size[1])
        self.scale = float(scale if scale is not None else town.config.camera_scale)
        # lines 1.5 output pixels wide always cover one output pixel fully, so they survive the averaging
        self.raster = raster or rasterize(town, self.scale / SUPERSAMPLE, min_line_px=SUPERSAMPLE + SUPERSAMPLE // 2)
        self._flat = self.raster.image.reshape(-1, 3)
        self._rows, self._cols = self.raster.image.shape[:2]
        ss = SUPERSAMPLE
        rows = (np.arange(self.height * ss) + 0.5) / ss  # output-pixel units, top to bottom
        cols = (np.arange(self.width * ss) + 0.5) / ss
        ego_row, ego_col = EGO_ROW_FRACTION * self.height, self.width / 2
        fwd, right = np.meshgrid((ego_row - rows) * self.scale, (cols - ego_col) * self.scale, indexing="ij")
        self._fwd, self._right = fwd.ravel(), right.ravel()
        self.view_radius = float(np.hypot(np.abs(fwd).max(), np.abs(right).max()))
        cfg = town.config
        self._colors = {"vehicle": np.array(cfg.vehicle_color, np.uint8), "ego": np.array(cfg.ego_color, np.uint8),
                        "obstacle": np.array(cfg.obstacle_color, np.uint8)}

    def sample_points(self, position: np.ndarray, heading: float) -> tuple[np.ndarray, np.ndarray]:
        """highway-env x and y of every sub-pixel sample for an ego at ``position`` facing ``heading``."""
        c, s = np.cos(heading), np.sin(heading)
        x = position[0] + self._fwd * c - self._right * s
        y = position[1] + self._fwd * s + self._right * c
        return x, y

    def render(self, position: np.ndarray, heading: float,
               objects: Iterable[tuple[np.ndarray, float, float, float, str]] = ()) -> np.ndarray:
        """Frame for an ego at ``position`` / ``heading`` (highway-env frame).

        ``objects`` are (position, heading, length, width, kind) rectangles, kind in {"vehicle", "ego",
        "obstacle"}; those out of view are skipped.
        """
        x, y = self.sample_points(position, heading)
        res, origin = self.raster.resolution, self.raster.origin
        col = np.clip(((x - origin[0]) / res).astype(np.int64), 0, self._cols - 1)
        row = np.clip(((y - origin[1]) / res).astype(np.int64), 0, self._rows - 1)
        samples = self._flat[row * self._cols + col]
        for obj_pos, obj_heading, length, width, kind in objects:
            dx, dy = x - obj_pos[0], y - obj_pos[1]
            if np.hypot(obj_pos[0] - position[0], obj_pos[1] - position[1]) > self.view_radius + length:
                continue
            c, s = np.cos(obj_heading), np.sin(obj_heading)
            inside = (np.abs(dx * c + dy * s) <= length / 2) & (np.abs(-dx * s + dy * c) <= width / 2)
            if inside.any():
                samples[inside] = self._colors[kind]
        ss = SUPERSAMPLE
        block = samples.reshape(self.height, ss, self.width, ss, 3)
        total = np.zeros((self.height, self.width, 3), np.uint16)
        for a in range(ss):
            for b in range(ss):
                total += block[:, a, :, b]
        return (total // (ss * ss)).astype(np.uint8)
