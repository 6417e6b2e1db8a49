"""ViNT action and goal labels: the only place where label maths lives.

Reproduces the official trainer's ``ViNT_Dataset._compute_actions`` (visualnav-transformer @ dca7981):
poses ``curr .. curr + H * spacing`` (step ``spacing``) expressed in the robot frame of the current pose,
x, y divided by ``metric_waypoint_spacing * waypoint_spacing``, yaw relative to the current yaw (not
wrapped, not scaled) and turned into ``(cos, sin)``.
"""

from __future__ import annotations

import numpy as np

from vint_adapt.geometry import to_robot_frame


def goal_in_ego_frame(
    origin: np.ndarray, yaw: float, goal: np.ndarray, normalizer: float = 1.0
) -> np.ndarray:
    """World point(s) ``goal [..., 2]`` in the ego frame at ``(origin, yaw)``, divided by ``normalizer``.

    ``normalizer`` is ``metric_waypoint_spacing * waypoint_spacing`` for normalised labels, 1 for metres.
    """
    return to_robot_frame(np.asarray(goal, dtype=np.float64), origin, float(yaw)) / float(normalizer)


def label_normalizer(metric_waypoint_spacing: float, waypoint_spacing: int, normalize: bool = True) -> float:
    """What label positions are divided by: ``metric_waypoint_spacing * waypoint_spacing``, or 1 (metres)."""
    return metric_waypoint_spacing * waypoint_spacing if normalize else 1.0


def action_labels(
    positions: np.ndarray,
    yaw: np.ndarray,
    curr_time: int,
    goal_time: int,
    len_traj_pred: int,
    waypoint_spacing: int,
    metric_waypoint_spacing: float,
    learn_angle: bool = True,
    normalize: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Official ViNT action label and goal position for one sample.

    Returns ``(actions, goal_pos)``: ``actions`` float64 ``[len_traj_pred, 4]`` as ``(x, y, cos, sin)``
    (``[len_traj_pred, 2]`` when ``learn_angle`` is false) and ``goal_pos`` float64 ``[2]``, the pose at
    ``min(goal_time, T - 1)`` in the robot frame. Past the trajectory end the last *sampled* pose is
    repeated, exactly as the official code pads.
    """
    positions = np.asarray(positions, dtype=np.float64)
    yaw = np.asarray(yaw, dtype=np.float64).reshape(-1)
    num_frames = positions.shape[0]
    if positions.shape != (num_frames, 2) or yaw.shape[0] != num_frames:
        raise ValueError(f"positions must be [T, 2] and yaw [T]; got {positions.shape} and {yaw.shape}")
    if not 0 <= curr_time < num_frames:
        raise ValueError(f"curr_time {curr_time} outside a trajectory of {num_frames} frames")
    if len_traj_pred < 1 or waypoint_spacing < 1:
        raise ValueError("len_traj_pred and waypoint_spacing must be >= 1")

    end = curr_time + len_traj_pred * waypoint_spacing + 1
    poses = positions[curr_time:end:waypoint_spacing]
    yaws = yaw[curr_time:end:waypoint_spacing]
    missing = len_traj_pred + 1 - yaws.shape[0]
    if missing > 0:
        poses = np.concatenate([poses, np.repeat(poses[-1:], missing, axis=0)], axis=0)
        yaws = np.concatenate([yaws, np.repeat(yaws[-1:], missing)])

    normalizer = label_normalizer(metric_waypoint_spacing, waypoint_spacing, normalize)
    waypoints = goal_in_ego_frame(poses[0], yaws[0], poses[1:], normalizer)
    goal_pos = goal_in_ego_frame(poses[0], yaws[0], positions[min(goal_time, num_frames - 1)], normalizer)

    if not learn_angle:
        return waypoints, goal_pos
    relative_yaw = yaws[1:] - yaws[0]
    actions = np.concatenate(
        [waypoints, np.cos(relative_yaw)[:, None], np.sin(relative_yaw)[:, None]], axis=-1
    )
    return actions, goal_pos
