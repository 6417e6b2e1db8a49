"""Rasterise a town's static map (road surface, lane markings, off-road ground) once, with PIL and numpy.

The egocentric camera samples this image per frame instead of asking highway-env's pygame renderer to draw,
which is world-aligned, scans every lane, and draws road and off-road in the same grey.
Raster pixel (row, col) covers highway-env position ``origin + (col, row) * resolution`` (y down = rows down).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw

from vint_adapt.sim.towns import ARMS, Town

LINE_WIDTH = 0.3  # painted line width [m]
DASH = (3.0, 3.0)  # centre-line dash on / off [m]
MARGIN = 20.0  # ground drawn beyond the outermost roads [m]


@dataclass
class MapRaster:
    """A rasterised town map."""

    image: np.ndarray  # uint8 [H, W, 3]
    road_mask: np.ndarray  # bool [H, W], True on the paved surface
    origin: np.ndarray  # highway-env position of pixel (0, 0)'s corner [m]
    resolution: float  # metres per pixel

    def to_pixels(self, points: np.ndarray) -> np.ndarray:
        """highway-env positions ``[..., 2]`` to fractional (col, row) pixel coordinates."""
        return (np.asarray(points) - self.origin) / self.resolution


def rasterize(town: Town, resolution: float, min_line_px: int = 1) -> MapRaster:
    """Draw ``town`` at ``resolution`` metres per pixel; painted lines are at least ``min_line_px`` wide."""
    cfg = town.config
    x0, y0, x1, y1 = town.bounds
    origin = np.array([x0 - MARGIN, y0 - MARGIN])
    size = (int(np.ceil((x1 - x0 + 2 * MARGIN) / resolution)), int(np.ceil((y1 - y0 + 2 * MARGIN) / resolution)))
    road = Image.new("L", size, 0)
    edge = Image.new("L", size, 0)
    centre = Image.new("L", size, 0)
    draw_road, draw_edge, draw_centre = ImageDraw.Draw(road), ImageDraw.Draw(edge), ImageDraw.Draw(centre)

    def px(points: np.ndarray) -> list[tuple[float, float]]:
        return [tuple(p) for p in ((np.asarray(points) - origin) / resolution).tolist()]

    w, s = cfg.lane_width, cfg.junction_half_size
    line_px = max(min_line_px, int(round(LINE_WIDTH / resolution)))
    line_w = line_px * resolution
    for junction in town.junctions:
        c = junction.center
        draw_road.polygon(px([c + [-s, -s], c + [s, -s], c + [s, s], c + [-s, s]]), fill=255)
        for name, vec in ARMS.items():
            u = np.array(vec, dtype=np.float64)
            n = np.array([-u[1], u[0]])
            if name not in junction.arms:
                # no road this way: the paved square stops at the far road edge
                draw_road.polygon(px([c + w * u + s * n, c + s * u + s * n, c + s * u - s * n, c + w * u - s * n]),
                                  fill=0)
        for k, a in enumerate(ARMS):
            b = list(ARMS)[(k + 1) % 4]
            if a in junction.arms and b in junction.arms:
                corner = c + s * (np.array(ARMS[a]) + np.array(ARMS[b]))
                r = (s - w) / resolution
                cx, cy = (corner - origin) / resolution
                draw_road.ellipse([cx - r, cy - r, cx + r, cy + r], fill=0)
        for name in junction.arms:  # stop line across each incoming lane, at the junction mouth
            u_in = -np.array(ARMS[name], dtype=np.float64)
            mouth = c - s * u_in
            right = np.array([-u_in[1], u_in[0]])
            draw_edge.line(px([mouth, mouth + (w - line_w) * right]), fill=255, width=line_px * 2)
    for path in town.roads:
        right = np.stack([-np.sin(path.headings), np.cos(path.headings)], axis=-1)
        left_edge, right_edge = path.points - w * right, path.points + w * right
        draw_road.polygon(px(np.concatenate([left_edge, right_edge[::-1]])), fill=255)
        inset = w - line_w
        draw_edge.line(px(path.points - inset * right), fill=255, width=line_px, joint="curve")
        draw_edge.line(px(path.points + inset * right), fill=255, width=line_px, joint="curve")
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path.points, axis=0), axis=1))])
        on = (arc % (DASH[0] + DASH[1])) < DASH[0]
        start = None
        for i, flag in enumerate(on):
            if flag and start is None:
                start = i
            if (not flag or i == len(on) - 1) and start is not None:
                if i - start >= 1:
                    draw_centre.line(px(path.points[start:i + 1]), fill=255, width=line_px)
                start = None
    road_mask = np.asarray(road) > 127
    rng = np.random.default_rng(cfg.layout_seed + 7919)
    image = np.where(road_mask[..., None], np.array(cfg.road_color, np.float32),
                     np.array(cfg.offroad_color, np.float32))
    if cfg.texture > 0:
        image = image + _grain(rng, road_mask.shape, resolution, cfg.texture)
    edge_mask = (np.asarray(edge) > 127) & road_mask
    centre_mask = np.asarray(centre) > 127
    image[edge_mask] = cfg.lane_line_color
    image[centre_mask] = cfg.centre_line_color
    return MapRaster(np.clip(image, 0, 255).astype(np.uint8), road_mask, origin, resolution)


def _grain(rng: np.random.Generator, shape: tuple[int, int], resolution: float, amplitude: float) -> np.ndarray:
    """Static ground texture: blobs of about a metre plus fine grain, so motion is visible on uniform ground."""
    cells = max(1, int(round(1.0 / resolution)))
    coarse = rng.normal(0.0, 1.0, (shape[0] // cells + 2, shape[1] // cells + 2)).astype(np.float32)
    blobs = np.kron(coarse, np.ones((cells, cells), np.float32))[: shape[0], : shape[1]]
    fine = rng.normal(0.0, 0.5, shape).astype(np.float32)
    return (amplitude * (blobs + fine))[..., None]

