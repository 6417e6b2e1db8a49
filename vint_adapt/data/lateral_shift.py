"""Viewpoint augmentation of top-down training items: the car moved sideways (``data.lateral_shift``) or turned
(``data.heading_shift``), with labels that steer it back.

Why: a policy given an image goal must read its lane offset and heading from the camera; the GPS goal carries
them, the image goal does not (``results/README.md``, session 18: the offset probe). Collected drives sit near
the lane centre, pointing along it, so the few target drives hold little off-centre driving to learn the
correction from. In a heading-up top-down frame (``camera: topdown``) a car displaced ``d`` metres to its left
sees the same ground ``d / scale`` pixels further right, so an item can be moved sideways exactly (PilotNet's
shifted views, without their perspective error): its context frames are shifted by ``n`` whole pixels
(``d = n * scale``, so the label is exact too), the ego car, which the camera draws at a fixed place, is
painted back there, and the columns that enter are the edge column repeated. A car turned by ``psi`` about its
centre sees the frame rotated about the ego's pixel by ``-psi`` (nearest pixels: resampling cannot redraw the
ground's texture, but it keeps its roughness), its corners filled from the frame's edge; turns are whole
multiples of :data:`YAW_STEP_DEG`, so the frames of a run of windows that share one turn are the same frames.

The labels become the recovery an autopilot would drive from there: the lateral deviation from the original
path decays as a critically damped return of time constant ``tau`` (``data.lateral_shift_recovery_s``, for both)
from its start, ``x(t) = (d (1 + t/tau) + v sin(psi) t) exp(-t/tau)`` (``v`` the path's speed; 0.5 s leaves
0.28 of an offset after 1.25 s, the rule-based autopilot's -0.72 m/m at the fifth waypoint measured by the
offset probe), so waypoint ``k`` lies at ``w_k + x(t_k) n_k`` (``n_k`` the path's left normal) in the original
frame, expressed in the moved car's frame, its heading turned by the return's slope. The goal is left where it
was: an image goal is the same frame (it shows the place to reach), a position goal is re-expressed in the moved
car's frame. The temporal distance label is unchanged.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import torch


YAW_STEP_DEG = 0.5  # data.heading_shift turns are whole multiples of this


def recovery_fraction(t: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """``(r(t), dr/dt)`` of the critically damped return ``r(t) = (1 + t/tau) exp(-t/tau)`` (``r(0) = 1``)."""
    t = np.asarray(t, dtype=np.float64)
    decay = np.exp(-t / tau)
    return (1.0 + t / tau) * decay, -(t / tau**2) * decay


def recovery_from_drift(t: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """``(q(t), dq/dt)`` of the critically damped return from a unit sideways speed at no offset,
    ``q(t) = t exp(-t/tau)`` (``q(0) = 0``, ``q'(0) = 1``)."""
    t = np.asarray(t, dtype=np.float64)
    decay = np.exp(-t / tau)
    return t * decay, (1.0 - t / tau) * decay


@dataclass(frozen=True)
class EgoBox:
    """The pixel rows / columns (inclusive) the top-down camera draws the ego car in, one frame's layout."""

    top: int
    bottom: int
    left: int
    right: int
    row: float  # the ego's centre, in continuous pixel coordinates (pixel i spans [i, i + 1))
    col: float

    @classmethod
    @functools.lru_cache(maxsize=None)  # one layout per frame size and scale; asked for on every shifted item
    def of_frame(cls, height: int, width: int, metres_per_pixel: float) -> "EgoBox":
        """Every pixel the ego's rectangle touches, even partly, in a ``height x width`` heading-up frame."""
        from vint_adapt.sim.camera import EGO_ROW_FRACTION
        from vint_adapt.sim.env import EgoVehicle

        row, col = EGO_ROW_FRACTION * height, width / 2
        half_rows, half_cols = EgoVehicle.LENGTH / 2 / metres_per_pixel, EgoVehicle.WIDTH / 2 / metres_per_pixel
        return cls(top=max(int(np.floor(row - half_rows)), 0), bottom=min(int(np.ceil(row + half_rows)) - 1, height - 1),
                   left=max(int(np.floor(col - half_cols)), 0), right=min(int(np.ceil(col + half_cols)) - 1, width - 1),
                   row=row, col=col)


def _check_frames(frames: torch.Tensor) -> None:
    if frames.dtype != torch.uint8 or frames.dim() != 3 or frames.shape[0] % 3:
        raise ValueError(f"expected uint8 [3k, H, W] frames, got {frames.dtype} {tuple(frames.shape)}")


def _repaint_ego(out: torch.Tensor, frames: torch.Tensor, ego: EgoBox) -> torch.Tensor:
    """``out`` with the ego box painted back from ``frames``: the camera draws the car there in every frame."""
    box = (slice(None), slice(ego.top, ego.bottom + 1), slice(ego.left, ego.right + 1))
    out[box] = frames[box]
    return out


def _into_turned_frame(x: np.ndarray, y: np.ndarray, yaw: float) -> tuple[np.ndarray, np.ndarray]:
    """Car-frame coordinates as a car turned ``yaw`` radians to its left, at the same place, sees them."""
    c, s = np.cos(yaw), np.sin(yaw)
    return c * x + s * y, -s * x + c * y


def shift_frames(frames: torch.Tensor, pixels: int, ego: EgoBox) -> torch.Tensor:
    """uint8 stacked top-down frames ``[3k, H, W]`` as seen from ``pixels`` columns to the left (> 0: the ground
    moves right), the ego car repainted at its place and the moved copy of it filled from the rows above and
    below it (linear in the row)."""
    _check_frames(frames)
    n, width = int(pixels), frames.shape[-1]
    if n == 0:
        return frames.clone()
    if abs(n) >= width:
        raise ValueError(f"a shift of {n} pixels leaves nothing of a {width}-pixel-wide frame")
    index = torch.clamp(torch.arange(width) - n, 0, width - 1)  # column c shows what column c - n showed
    out = frames[..., index].clone()
    above, below = ego.top - 1, ego.bottom + 1
    left, right = max(ego.left + n, 0), min(ego.right + n, width - 1)
    if above >= 0 and below < frames.shape[1] and left <= right:
        rows = torch.arange(ego.top, ego.bottom + 1, dtype=torch.float32)
        weight = ((rows - above) / (below - above))[:, None]  # [rows, 1]
        top_row, bottom_row = out[:, above, left:right + 1].float(), out[:, below, left:right + 1].float()
        fill = top_row[:, None, :] * (1 - weight) + bottom_row[:, None, :] * weight
        out[:, ego.top:ego.bottom + 1, left:right + 1] = fill.round().to(torch.uint8)
    return _repaint_ego(out, frames, ego)


def rotate_frames(frames: torch.Tensor, yaw: float, ego: EgoBox) -> torch.Tensor:
    """uint8 stacked top-down frames ``[3k, H, W]`` as seen by the car turned ``yaw`` radians to its left about its
    centre (> 0: the ground turns clockwise), each pixel the nearest one seen, the edge pixels repeated where the
    frame saw nothing, the ego car repainted at its place."""
    _check_frames(frames)
    if yaw == 0:
        return frames.clone()
    height, width = frames.shape[-2:]
    # an output pixel's offset from the ego (u right, v forward, pixels) looked up where the unturned car saw it
    v, u = torch.meshgrid(ego.row - (torch.arange(height) + 0.5), torch.arange(width) + 0.5 - ego.col, indexing="ij")
    c, s = float(np.cos(yaw)), float(np.sin(yaw))
    source_u, source_v = c * u - s * v, s * u + c * v
    grid = torch.stack([2 * (ego.col + source_u) / width - 1, 2 * (ego.row - source_v) / height - 1], dim=-1)
    # nearest, not bilinear: every pixel keeps a value the camera drew, so a turned frame's ground texture is
    # as rough as a rendered one's (bilinear smooths it by a fifth, a cue that would tell turned items apart)
    out = torch.nn.functional.grid_sample(frames.float()[None], grid[None].float(), mode="nearest",
                                          padding_mode="border", align_corners=False)[0].to(torch.uint8)
    return _repaint_ego(out, frames, ego)


def recovered_actions(actions: np.ndarray, offset: float, times: np.ndarray, tau: float,
                      yaw: float = 0.0) -> np.ndarray:
    """Waypoint labels ``[H, 4]`` (x, y, cos, sin) or ``[H, 2]`` of a car displaced ``offset`` to its left (label
    units) and turned ``yaw`` radians to its left, returning to the original path as the module docstring says
    (:func:`recovery_fraction`, :func:`recovery_from_drift`), in the moved car's frame; ``times`` [H] in seconds."""
    actions = np.asarray(actions, dtype=np.float64)
    xy = actions[:, :2]
    step = np.diff(np.concatenate([np.zeros((1, 2)), xy], axis=0), axis=0)  # from the car to each waypoint in turn
    if actions.shape[1] == 4:
        heading = np.arctan2(actions[:, 3], actions[:, 2])
    else:  # no heading labels: the path's direction from its own points
        heading = np.arctan2(step[:, 1], step[:, 0])
    dt = np.diff(np.concatenate([[0.0], times]))
    speed = np.linalg.norm(step, axis=1) / np.maximum(dt, 1e-9)  # label units a second
    r, dr = recovery_fraction(times, tau)
    q, dq = recovery_from_drift(times, tau)
    drift = speed[0] * np.sin(yaw)  # the turned car's sideways speed off the path at the start
    deviation, rate = offset * r + drift * q, offset * dr + drift * dq
    normal = np.stack([-np.sin(heading), np.cos(heading)], axis=1)
    moved = xy + deviation[:, None] * normal - np.array([0.0, offset])  # from the displaced car, unturned axes
    out = actions.copy()
    out[:, 0], out[:, 1] = _into_turned_frame(moved[:, 0], moved[:, 1], yaw)
    if actions.shape[1] == 4:
        # the return's lateral velocity against the path's speed turns the heading; the car's own turn is undone
        turned = heading + np.arctan2(rate, np.maximum(speed, 1e-6)) - yaw
        out[:, 2], out[:, 3] = np.cos(turned), np.sin(turned)
    return out


def moved_goal(goal_pos: np.ndarray, offset: float, yaw: float) -> np.ndarray:
    """A position goal ``[2]`` (label units, car frame) as the car displaced ``offset`` left and turned ``yaw``
    left sees it."""
    return np.array(_into_turned_frame(float(goal_pos[0]), float(goal_pos[1]) - offset, yaw))


def max_shift_pixels(max_metres: float, metres_per_pixel: float) -> int:
    """The largest whole-pixel shift within ``max_metres``, or a ValueError when not even one pixel fits."""
    most = int(np.floor(max_metres / metres_per_pixel + 1e-9))
    if most < 1:
        raise ValueError(f"data.lateral_shift_max_m={max_metres} is less than one pixel ({metres_per_pixel} m) of "
                         "these frames: no shift can be drawn")
    return most


def draw_shift_pixels(rng: np.random.Generator, max_metres: float, metres_per_pixel: float) -> int:
    """A non-zero whole-pixel shift, uniform over ``1 .. max_shift_pixels(...)`` either way."""
    return _draw_nonzero(rng, max_shift_pixels(max_metres, metres_per_pixel))


def max_yaw_steps(max_degrees: float) -> int:
    """The largest turn within ``max_degrees`` in whole :data:`YAW_STEP_DEG` steps, or a ValueError below one."""
    most = int(np.floor(max_degrees / YAW_STEP_DEG + 1e-9))
    if most < 1:
        raise ValueError(f"data.heading_shift_max_deg={max_degrees} is less than one turn step ({YAW_STEP_DEG} "
                         "degrees): no turn can be drawn")
    return most


def draw_yaw_steps(rng: np.random.Generator, max_degrees: float) -> int:
    """A non-zero turn in whole :data:`YAW_STEP_DEG` steps, uniform over ``1 .. max_yaw_steps(...)`` either way."""
    return _draw_nonzero(rng, max_yaw_steps(max_degrees))


def _draw_nonzero(rng: np.random.Generator, most: int) -> int:
    magnitude = int(rng.integers(1, most + 1))
    return magnitude if rng.random() < 0.5 else -magnitude
