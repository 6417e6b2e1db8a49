"""Coordinate conventions: the one place that converts between frames.

Conventions used everywhere in vint_adapt:

* **World frame** (datasets, ``traj_data.pkl``): right-handed, metres, x east / y north, yaw in radians
  counter-clockwise from +x. This is the official ViNT dataset convention.
* **Robot (ego) frame** (labels, waypoints, GPS goals): x forward, y left, yaw relative to the robot.
* **highway-env frame**: x right, y *down* on screen, heading positive clockwise on screen. A positive
  heading change in highway-env is a right turn. :func:`sim_to_world` / :func:`world_to_sim` are the only
  conversions between it and the world frame.
"""

from __future__ import annotations

import numpy as np


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Wrap angles to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


def yaw_rotmat(yaw: float) -> np.ndarray:
    """2x2 rotation matrix of a counter-clockwise rotation by ``yaw``."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]], dtype=np.float64)


def to_robot_frame(points: np.ndarray, origin: np.ndarray, yaw: float) -> np.ndarray:
    """Express world points ``[..., 2]`` in the frame of a robot at ``origin`` facing ``yaw``.

    Result is x forward, y left (the ViNT label frame).
    """
    points = np.asarray(points, dtype=np.float64)
    rotmat = yaw_rotmat(yaw)
    return (points - np.asarray(origin, dtype=np.float64)) @ rotmat


def from_robot_frame(points: np.ndarray, origin: np.ndarray, yaw: float) -> np.ndarray:
    """Inverse of :func:`to_robot_frame`: robot-frame points back to world coordinates."""
    points = np.asarray(points, dtype=np.float64)
    return points @ yaw_rotmat(yaw).T + np.asarray(origin, dtype=np.float64)


def sim_to_world(position: np.ndarray, heading: np.ndarray | float) -> tuple[np.ndarray, np.ndarray | float]:
    """Convert a highway-env position ``[..., 2]`` and heading to the world frame (flip y, negate yaw)."""
    position = np.asarray(position, dtype=np.float64)
    world = position.copy()
    world[..., 1] = -world[..., 1]
    return world, wrap_angle(-np.asarray(heading, dtype=np.float64))


def world_to_sim(position: np.ndarray, yaw: np.ndarray | float) -> tuple[np.ndarray, np.ndarray | float]:
    """Convert a world-frame position and yaw to highway-env's frame (the map is its own inverse)."""
    return sim_to_world(position, yaw)
