"""Egocentric RGB cameras over the rasterised town map: a heading-up top-down crop, or a forward-facing view.

Both gather the static map once per frame through a precomputed grid of ground sample offsets (forward and
right of the ego, metres), rotated to the ego heading, from a raster drawn once (nearest neighbour), and
average ``SUPERSAMPLE x SUPERSAMPLE`` samples per output pixel, which anti-aliases thin lane lines.

* :class:`TopDownCamera` (``camera: topdown``): the map seen from above, ``camera_scale`` metres per pixel,
  the ego in the lower part of the frame looking up; vehicles are flat rectangles.
* :class:`ForwardCamera` (``camera: forward``): a pinhole camera at driver height looking ahead and a little
  down, like the paper's CARLA camera and the official ViNT data. Each pixel's ray is intersected with the
  ground plane; rays above the horizon see the sky. Vehicles and parked cars are boxes with height, drawn far
  to near, so they occlude the road and each other.

:func:`make_camera` picks the one a town's config names.
"""

from __future__ import annotations

from typing import Iterable

import numpy as np
from PIL import Image, ImageDraw

from vint_adapt.model.config import IMAGE_SIZE
from vint_adapt.sim.raster import MapRaster, rasterize
from vint_adapt.sim.towns import Town

SUPERSAMPLE = 2
EGO_ROW_FRACTION = 0.78  # top-down: the ego's row, as a fraction of the frame height from the top
# forward camera geometry (what a small car's dash camera sees)
FORWARD_FOV = np.deg2rad(100.0)  # horizontal field of view
FORWARD_PITCH = np.deg2rad(18.0)  # optical axis below the horizontal
FORWARD_MOUNT = 0.5  # [m] ahead of the car's centre (the driver's seat of a 4.5 m car, roughly)
FORWARD_RESOLUTION = 0.1  # [m] per raster pixel: the road close ahead spans many output pixels
FORWARD_RANGE = 80.0  # [m] ground farther than this fades into the horizon colour
OBJECT_HEIGHT = {"vehicle": 1.5, "obstacle": 1.5}  # [m] (the ego is not drawn: the camera sits inside it)
SKY_TOP, SKY_HORIZON = np.array([110.0, 150.0, 215.0]), np.array([200.0, 215.0, 235.0])

Objects = Iterable[tuple[np.ndarray, float, float, float, str]]


class _MapCamera:
    """Shared machinery: ground sample offsets -> map colours -> supersampled frame."""

    def __init__(self, town: Town, image_size: tuple[int, int], raster: MapRaster) -> None:
        self.town = town
        self.height, self.width = int(image_size[0]), int(image_size[1])
        self.raster = raster
        self._flat = raster.image.reshape(-1, 3)
        self._rows, self._cols = raster.image.shape[:2]
        cfg = town.config
        self._colors = {"vehicle": np.array(cfg.vehicle_color, np.uint8), "ego": np.array(cfg.ego_color, np.uint8),
                        "obstacle": np.array(cfg.obstacle_color, np.uint8)}
        # filled by the subclass: ground offsets [m] of every sub-pixel sample (forward, right of the ego)
        self._fwd = self._right = np.zeros(0)

    def sample_points(self, position: np.ndarray, heading: float) -> tuple[np.ndarray, np.ndarray]:
        """highway-env x and y of every sub-pixel ground sample for an ego at ``position`` facing ``heading``."""
        c, s = np.cos(heading), np.sin(heading)
        x = position[0] + self._fwd * c - self._right * s
        y = position[1] + self._fwd * s + self._right * c
        return x, y

    def _ground(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        res, origin = self.raster.resolution, self.raster.origin
        col = np.clip(((x - origin[0]) / res).astype(np.int64), 0, self._cols - 1)
        row = np.clip(((y - origin[1]) / res).astype(np.int64), 0, self._rows - 1)
        return self._flat[row * self._cols + col]

    def _downsample(self, samples: np.ndarray) -> np.ndarray:
        ss = SUPERSAMPLE
        block = samples.reshape(self.height, ss, self.width, ss, 3).astype(np.uint16)
        return (block.sum(axis=(1, 3)) // (ss * ss)).astype(np.uint8)


class TopDownCamera(_MapCamera):
    """Renders ``uint8 [H, W, 3]`` heading-up top-down frames of a town (highway-env frame in, pixels out)."""

    def __init__(self, town: Town, image_size: tuple[int, int] = IMAGE_SIZE, scale: float | None = None,
                 raster: MapRaster | None = None) -> None:
        self.scale = float(scale if scale is not None else town.config.camera_scale)
        # lines 1.5 output pixels wide always cover one output pixel fully, so they survive the averaging
        raster = raster or rasterize(town, self.scale / SUPERSAMPLE, min_line_px=SUPERSAMPLE + SUPERSAMPLE // 2)
        super().__init__(town, image_size, raster)
        ss = SUPERSAMPLE
        rows = (np.arange(self.height * ss) + 0.5) / ss  # output-pixel units, top to bottom
        cols = (np.arange(self.width * ss) + 0.5) / ss
        ego_row, ego_col = EGO_ROW_FRACTION * self.height, self.width / 2
        fwd, right = np.meshgrid((ego_row - rows) * self.scale, (cols - ego_col) * self.scale, indexing="ij")
        self._fwd, self._right = fwd.ravel(), right.ravel()
        self.view_radius = float(np.hypot(np.abs(fwd).max(), np.abs(right).max()))

    def render(self, position: np.ndarray, heading: float, objects: Objects = ()) -> np.ndarray:
        """Frame for an ego at ``position`` / ``heading`` (highway-env frame).

        ``objects`` are (position, heading, length, width, kind) rectangles, kind in {"vehicle", "ego",
        "obstacle"}; those out of view are skipped.
        """
        x, y = self.sample_points(position, heading)
        samples = self._ground(x, y)
        for obj_pos, obj_heading, length, width, kind in objects:
            dx, dy = x - obj_pos[0], y - obj_pos[1]
            if np.hypot(obj_pos[0] - position[0], obj_pos[1] - position[1]) > self.view_radius + length:
                continue
            c, s = np.cos(obj_heading), np.sin(obj_heading)
            inside = (np.abs(dx * c + dy * s) <= length / 2) & (np.abs(-dx * s + dy * c) <= width / 2)
            if inside.any():
                samples[inside] = self._colors[kind]
        return self._downsample(samples)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Robot-frame ground points ``[N, 2]`` (x forward, y left, metres) -> (col, row) output pixels."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        row = EGO_ROW_FRACTION * self.height - points[:, 0] / self.scale
        col = self.width / 2 - points[:, 1] / self.scale
        return np.stack([col, row], axis=1)


class ForwardCamera(_MapCamera):
    """Renders ``uint8 [H, W, 3]`` forward-facing perspective frames (module docstring).

    The camera sits ``camera_height`` metres above the ground (the town's config), :data:`FORWARD_MOUNT`
    ahead of the car's centre, pitched down by :data:`FORWARD_PITCH`, with a horizontal field of view of
    :data:`FORWARD_FOV`. The ego car itself is not drawn (the camera is inside it).
    """

    def __init__(self, town: Town, image_size: tuple[int, int] = IMAGE_SIZE, raster: MapRaster | None = None) -> None:
        raster = raster or rasterize(town, FORWARD_RESOLUTION, min_line_px=2)
        super().__init__(town, image_size, raster)
        self.camera_height = float(town.config.camera_height)
        self.focal = (self.width / 2) / np.tan(FORWARD_FOV / 2)  # [output pixels]
        ss = SUPERSAMPLE
        v, u = np.meshgrid((np.arange(self.height * ss) + 0.5) / ss, (np.arange(self.width * ss) + 0.5) / ss,
                           indexing="ij")
        x_img, y_img = (u - self.width / 2) / self.focal, (v - self.height / 2) / self.focal  # right, down
        cp, sp = np.cos(FORWARD_PITCH), np.sin(FORWARD_PITCH)
        fwd, down = cp - y_img * sp, sp + y_img * cp  # ray direction (forward, right = x_img, down)
        ground = down > 1e-6
        t = np.where(ground, self.camera_height / np.where(ground, down, 1.0), np.inf)
        distance = np.where(ground, t * np.hypot(fwd, x_img), np.inf)
        self._fwd = np.where(ground, FORWARD_MOUNT + t * fwd, 0.0).ravel()
        self._right = np.where(ground, t * x_img, 0.0).ravel()
        # the far ground fades into the horizon colour (a little haze hides the aliasing of distant texture)
        self._haze = np.clip(distance / FORWARD_RANGE, 0.0, 1.0).ravel()[:, None] ** 2
        elevation = np.arctan2(-down, fwd)  # above the horizon: sky, lighter towards it
        sky = np.clip(elevation / (FORWARD_FOV / 2), 0.0, 1.0)[..., None]
        self._sky = (SKY_HORIZON + (SKY_TOP - SKY_HORIZON) * sky).reshape(-1, 3)
        self._is_sky = ~ground.ravel()
        self._horizon = 0.5 * SKY_HORIZON + 0.5 * np.asarray(town.config.offroad_color, np.float64)
        self.view_radius = FORWARD_RANGE

    def render(self, position: np.ndarray, heading: float, objects: Objects = ()) -> np.ndarray:
        """Frame for an ego at ``position`` / ``heading`` (highway-env frame); ``objects`` as for the top-down
        camera ((position, heading, length, width, kind) boxes); the ego's own box is skipped."""
        x, y = self.sample_points(position, heading)
        samples = self._ground(x, y) * (1.0 - self._haze) + self._horizon * self._haze
        samples[self._is_sky] = self._sky[self._is_sky]
        frame = samples.reshape(self.height * SUPERSAMPLE, self.width * SUPERSAMPLE, 3)
        boxes = [(self._to_camera(position, heading, np.asarray(p)), h, length, width, kind)
                 for p, h, length, width, kind in objects if kind != "ego"]
        boxes = [b for b in boxes if 0.0 < b[0][0] < self.view_radius]
        if boxes:
            image = Image.fromarray(np.clip(frame, 0, 255).astype(np.uint8))
            draw = ImageDraw.Draw(image)
            for centre, obj_heading, length, width, kind in sorted(boxes, key=lambda b: -b[0][0]):  # far to near
                self._draw_box(draw, centre, obj_heading - heading, length, width, kind)
            frame = np.asarray(image, dtype=np.float32)
        return self._downsample(np.clip(frame, 0, 255).reshape(-1, 3))

    def _to_camera(self, position: np.ndarray, heading: float, point: np.ndarray) -> np.ndarray:
        """highway-env point -> (forward, right) metres from the camera."""
        d = point - position
        c, s = np.cos(heading), np.sin(heading)
        return np.array([d[0] * c + d[1] * s - FORWARD_MOUNT, -d[0] * s + d[1] * c])

    def _pixels(self, fwd: np.ndarray, right: np.ndarray, up: np.ndarray) -> np.ndarray:
        """Camera-relative points -> supersampled (col, row); points must lie in front of the camera."""
        cp, sp = np.cos(FORWARD_PITCH), np.sin(FORWARD_PITCH)
        down = self.camera_height - up
        z = fwd * cp + down * sp  # along the optical axis
        y = -fwd * sp + down * cp
        ss = SUPERSAMPLE
        return np.stack([(self.width / 2 + self.focal * right / z) * ss,
                         (self.height / 2 + self.focal * y / z) * ss], axis=-1)

    def _draw_box(self, draw: ImageDraw.ImageDraw, centre: np.ndarray, relative_heading: float, length: float,
                  width: float, kind: str) -> None:
        """Fill the silhouette of an object's box (sides darker than the top) on the supersampled frame."""
        c, s = np.cos(relative_heading), np.sin(relative_heading)
        corners = np.array([[a * length / 2, b * width / 2] for a, b in ((1, 1), (1, -1), (-1, -1), (-1, 1))])
        # highway-env's y points right of the heading, as the camera's "right" does
        fwd = centre[0] + corners[:, 0] * c - corners[:, 1] * s
        right = centre[1] + corners[:, 0] * s + corners[:, 1] * c
        if np.any(fwd < 0.3):  # beside or behind the camera: not in the view
            return
        height = OBJECT_HEIGHT[kind]
        base = self._pixels(fwd, right, np.zeros(4))
        top = self._pixels(fwd, right, np.full(4, height))
        color = self._colors[kind].astype(np.float32)
        side, roof = tuple(int(v) for v in 0.7 * color), tuple(int(v) for v in np.minimum(color * 1.1 + 10, 255))
        for k in range(4):
            j = (k + 1) % 4
            draw.polygon([tuple(base[k]), tuple(base[j]), tuple(top[j]), tuple(top[k])], fill=side)
        draw.polygon([tuple(p) for p in top], fill=roof)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Robot-frame ground points ``[N, 2]`` (x forward, y left, metres) -> (col, row) output pixels
        (points behind the camera come out as NaN)."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        fwd, right = points[:, 0] - FORWARD_MOUNT, -points[:, 1]
        return self._pixels(np.where(fwd > 0.1, fwd, np.nan), right, np.zeros(len(points))) / SUPERSAMPLE


def make_camera(town: Town, image_size: tuple[int, int] = IMAGE_SIZE) -> TopDownCamera | ForwardCamera:
    """The camera the town's config names (``camera: topdown | forward``; TownConfig checks the name)."""
    return CAMERA_CLASSES[town.config.camera](town, image_size)


CAMERA_CLASSES = {"topdown": TopDownCamera, "forward": ForwardCamera}  # one per name of sim.towns.CAMERAS
