"""Lateral-shift augmentation of top-down training items (``data.lateral_shift``): the car moved sideways, and
labels that steer it back.

Why: a policy given an image goal must read its lane offset from the camera; the GPS goal carries it, the image
goal does not (``results/README.md``, session 18: the offset probe). Collected drives sit near the lane centre,
so the few target drives hold little off-centre driving to learn the correction from. In a heading-up top-down
frame (``camera: topdown``) a car displaced ``d`` metres to its left sees the same ground ``d / scale`` pixels
further right, so an item can be moved sideways exactly (PilotNet's shifted views, without their perspective
error): its context frames are shifted by ``n`` whole pixels (``d = n * scale``, so the label is exact too), the
ego car, which the camera draws at a fixed place, is painted back there, and the columns that enter are the
edge column repeated.

The labels become the recovery an autopilot would drive from there: the displacement decays along the
original path as a critically damped return ``r(t) = (1 + t/tau) exp(-t/tau)`` (``tau`` =
``data.lateral_shift_recovery_s``; 0.5 s gives 0.28 of it left after 1.25 s, the rule-based autopilot's
-0.72 m/m at the fifth waypoint measured by the offset probe), so waypoint ``k`` lies at
``w_k + d r(t_k) n_k`` (``n_k`` the path's left normal) in the original frame, its heading turned by the
return's slope. The goal is left where it was: an image goal is the same frame (it shows the place to reach),
a position goal moves by ``-d`` in the car's frame. The temporal distance label is unchanged.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import torch


def recovery_fraction(t: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """``(r(t), dr/dt)`` of the critically damped return ``r(t) = (1 + t/tau) exp(-t/tau)`` (``r(0) = 1``)."""
    t = np.asarray(t, dtype=np.float64)
    decay = np.exp(-t / tau)
    return (1.0 + t / tau) * decay, -(t / tau**2) * decay


@dataclass(frozen=True)
class EgoBox:
    """The pixel rows / columns (inclusive) the top-down camera draws the ego car in, one frame's layout."""

    top: int
    bottom: int
    left: int
    right: int

    @classmethod
    @functools.lru_cache(maxsize=None)  # one layout per frame size and scale; asked for on every shifted item
    def of_frame(cls, height: int, width: int, metres_per_pixel: float) -> "EgoBox":
        """Every pixel the ego's rectangle touches, even partly, in a ``height x width`` heading-up frame."""
        from vint_adapt.sim.camera import EGO_ROW_FRACTION
        from vint_adapt.sim.env import EgoVehicle

        row, col = EGO_ROW_FRACTION * height, width / 2
        half_rows, half_cols = EgoVehicle.LENGTH / 2 / metres_per_pixel, EgoVehicle.WIDTH / 2 / metres_per_pixel
        return cls(top=max(int(np.floor(row - half_rows)), 0), bottom=min(int(np.ceil(row + half_rows)) - 1, height - 1),
                   left=max(int(np.floor(col - half_cols)), 0), right=min(int(np.ceil(col + half_cols)) - 1, width - 1))


def shift_frames(frames: torch.Tensor, pixels: int, ego: EgoBox) -> torch.Tensor:
    """uint8 stacked top-down frames ``[3k, H, W]`` as seen from ``pixels`` columns to the left (> 0: the ground
    moves right), the ego car repainted at its place and the moved copy of it filled from the rows above and
    below it (linear in the row)."""
    if frames.dtype != torch.uint8 or frames.dim() != 3 or frames.shape[0] % 3:
        raise ValueError(f"expected uint8 [3k, H, W] frames, got {frames.dtype} {tuple(frames.shape)}")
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
    box = (slice(None), slice(ego.top, ego.bottom + 1), slice(ego.left, ego.right + 1))
    out[box] = frames[box]
    return out


def recovered_actions(actions: np.ndarray, offset: float, times: np.ndarray, tau: float) -> np.ndarray:
    """Waypoint labels ``[H, 4]`` (x, y, cos, sin) or ``[H, 2]`` of a car displaced ``offset`` to its left (label
    units), returning to the original path as :func:`recovery_fraction` says; ``times`` [H] in seconds."""
    actions = np.asarray(actions, dtype=np.float64)
    xy = actions[:, :2]
    step = np.diff(np.concatenate([np.zeros((1, 2)), xy], axis=0), axis=0)  # from the car to each waypoint in turn
    if actions.shape[1] == 4:
        heading = np.arctan2(actions[:, 3], actions[:, 2])
    else:  # no heading labels: the path's direction from its own points
        heading = np.arctan2(step[:, 1], step[:, 0])
    r, dr = recovery_fraction(times, tau)
    normal = np.stack([-np.sin(heading), np.cos(heading)], axis=1)
    out = actions.copy()
    out[:, :2] = xy + offset * r[:, None] * normal - np.array([0.0, offset])
    if actions.shape[1] == 4:
        # the return's lateral velocity against the path's speed (label units a second) turns the heading
        dt = np.diff(np.concatenate([[0.0], times]))
        speed = np.linalg.norm(step, axis=1) / np.maximum(dt, 1e-9)
        turned = heading + np.arctan2(offset * dr, np.maximum(speed, 1e-6))
        out[:, 2], out[:, 3] = np.cos(turned), np.sin(turned)
    return out


def max_shift_pixels(max_metres: float, metres_per_pixel: float) -> int:
    """The largest whole-pixel shift within ``max_metres``, or a ValueError when not even one pixel fits."""
    most = int(np.floor(max_metres / metres_per_pixel + 1e-9))
    if most < 1:
        raise ValueError(f"data.lateral_shift_max_m={max_metres} is less than one pixel ({metres_per_pixel} m) of "
                         "these frames: no shift can be drawn")
    return most


def draw_shift_pixels(rng: np.random.Generator, max_metres: float, metres_per_pixel: float) -> int:
    """A non-zero whole-pixel shift, uniform over ``1 .. max_shift_pixels(...)`` either way."""
    magnitude = int(rng.integers(1, max_shift_pixels(max_metres, metres_per_pixel) + 1))
    return magnitude if rng.random() < 0.5 else -magnitude
