"""Action / goal labels reproduce the official ViNT label code."""

import json
from pathlib import Path

import numpy as np
import pytest

from vint_adapt.data import action_labels

ANCHOR = json.loads(Path("/work/shared/anchors/vint_label_anchor.json").read_text())


def _anchor_labels(**overrides):
    traj, p = ANCHOR["trajectory"], dict(ANCHOR["params"])
    p.update(overrides)
    return action_labels(
        np.array(traj["position"]), np.array(traj["yaw"]), p["curr_time"], p["goal_time"],
        p["len_traj_pred"], p["waypoint_spacing"], p["metric_waypoint_spacing"],
        learn_angle=p["learn_angle"], normalize=p["normalize"],
    )


def test_anchor_xy_cos_sin_and_goal():
    actions, goal_pos = _anchor_labels()
    assert actions.shape == (5, 4)
    np.testing.assert_allclose(actions, ANCHOR["action_label_xy_cos_sin"], atol=1e-6, rtol=0)
    np.testing.assert_allclose(goal_pos, ANCHOR["goal_pos"], atol=1e-6, rtol=0)


def test_anchor_xy_yaw():
    xy_yaw = np.array(ANCHOR["action_label_xy_yaw"])
    xy, goal_pos = _anchor_labels(learn_angle=False)
    assert xy.shape == (5, 2)
    np.testing.assert_allclose(xy, xy_yaw[:, :2], atol=1e-6, rtol=0)
    np.testing.assert_allclose(goal_pos, ANCHOR["goal_pos"], atol=1e-6, rtol=0)
    actions, _ = _anchor_labels()
    np.testing.assert_allclose(np.arctan2(actions[:, 3], actions[:, 2]), xy_yaw[:, 2], atol=1e-6, rtol=0)


def test_unnormalized_labels_are_metres():
    metres, _ = _anchor_labels(normalize=False)
    normed, _ = _anchor_labels()
    np.testing.assert_allclose(metres[:, :2], normed[:, :2] * 0.25, atol=1e-12)
    np.testing.assert_allclose(metres[:, 2:], normed[:, 2:], atol=1e-12)


def _line(num_frames, step, heading, origin=(3.0, -2.0)):
    t = np.arange(num_frames, dtype=np.float64)
    pos = np.asarray(origin) + step * t[:, None] * np.array([np.cos(heading), np.sin(heading)])
    return pos, np.full(num_frames, heading)


def test_robot_frame_is_x_forward_y_left():
    pos, yaw = _line(12, 0.5, np.pi / 2)  # driving north
    actions, goal = action_labels(pos, yaw, 2, 6, 3, 1, 0.5)
    np.testing.assert_allclose(actions[:, 0], [1, 2, 3], atol=1e-12)
    np.testing.assert_allclose(actions[:, 1:], [[0, 1, 0]] * 3, atol=1e-12)
    np.testing.assert_allclose(goal, [4, 0], atol=1e-12)
    # A goal to the west of a north-facing robot is on its left.
    pos[6] = pos[2] + np.array([-1.0, 0.0])
    _, goal = action_labels(pos, yaw, 2, 6, 3, 1, 0.5)
    np.testing.assert_allclose(goal, [0, 2], atol=1e-12)


def test_spacing_scales_normalisation_and_strides():
    pos, yaw = _line(30, 0.25, 0.3)
    actions, goal = action_labels(pos, yaw, 4, 10, 3, 2, 0.25)
    # Each waypoint is 2 frames = 0.5 m = 1 normalised unit ahead.
    np.testing.assert_allclose(actions[:, :2], [[1, 0], [2, 0], [3, 0]], atol=1e-12)
    np.testing.assert_allclose(goal, [3, 0], atol=1e-12)


def test_padding_repeats_last_sampled_pose_like_official():
    pos, yaw = _line(8, 0.25, 0.0)
    actions, goal = action_labels(pos, yaw, 5, 50, 5, 1, 0.25)
    np.testing.assert_allclose(actions[:, 0], [1, 2, 2, 2, 2], atol=1e-12)
    np.testing.assert_allclose(goal, [2, 0], atol=1e-12)  # goal index clipped to T - 1
    # With spacing 2 the slice 5, 7, 9 stops at 9 and is padded with 9, not the final frame 10.
    pos, yaw = _line(11, 0.25, 0.0)
    actions, _ = action_labels(pos, yaw, 5, 7, 4, 2, 0.25)
    np.testing.assert_allclose(actions[:, 0], [1, 2, 2, 2], atol=1e-12)


def test_relative_yaw_is_not_wrapped_before_cos_sin():
    pos, _ = _line(10, 0.25, 0.0)
    yaw = np.linspace(3.0, 3.9, 10)  # crosses +pi
    actions, _ = action_labels(pos, yaw, 0, 3, 3, 1, 0.25)
    rel = yaw[1:4] - yaw[0]
    np.testing.assert_allclose(actions[:, 2], np.cos(rel), atol=1e-12)
    np.testing.assert_allclose(actions[:, 3], np.sin(rel), atol=1e-12)


def test_rejects_bad_inputs():
    pos, yaw = _line(10, 0.25, 0.0)
    with pytest.raises(ValueError):
        action_labels(pos, yaw, 10, 10, 3, 1, 0.25)
    with pytest.raises(ValueError):
        action_labels(pos[:, :1], yaw, 0, 3, 3, 1, 0.25)
