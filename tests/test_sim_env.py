"""The gymnasium env: registration, timing, action and frame conventions, evaluation API, autopilot."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import gymnasium as gym
import numpy as np
import pytest

import vint_adapt.sim  # noqa: F401  (registers the env id)
from vint_adapt.geometry import sim_to_world
from vint_adapt.sim.autopilot import RouteAutopilot
from vint_adapt.sim.env import ENV_ID, TownEnv


@pytest.fixture(scope="module")
def env():
    return TownEnv("target", traffic=False, max_steps=None)


def test_gym_make_and_spaces():
    made = gym.make(ENV_ID, town="test", max_steps=3)
    obs, info = made.reset(seed=0)
    assert made.observation_space.contains(obs)
    for _ in range(3):
        obs, reward, terminated, truncated, info = made.step(made.action_space.sample())
    assert truncated or terminated
    for key in ("position", "yaw", "progress", "lateral_offset", "collision", "off_road", "in_lane", "arrived"):
        assert key in info
    made.close()


def test_policy_step_is_a_quarter_second(env):
    env.reset(seed=0)
    env.step(np.zeros(2))
    assert env.frame_skip == 5 and abs(env.time - 0.25) < 1e-9
    with pytest.raises(ValueError, match="multiple"):
        TownEnv("target", sim_hz=15, policy_hz=4)


def test_route_world_frame_api(env):
    env.reset(seed=1)
    poly = env.route_polyline()
    np.testing.assert_allclose(poly, sim_to_world(env.route.points, env.route.heading)[0])
    position, yaw = env.ego_pose()
    np.testing.assert_allclose(position, poly[0], atol=1e-6)
    assert abs(env.lateral_offset) < 1e-6 and env.progress < 1e-6
    assert env.route_lanes == env.route.lanes
    spans = env.route_commands()
    assert spans and all(s["command"] in ("left", "right", "straight") for s in spans)


def test_left_steering_is_positive_offset_and_yaw(env):
    env.reset(seed=2, options={"speed": 6.0})
    _, yaw0 = env.ego_pose()
    for _ in range(3):
        _, _, _, _, info = env.step(np.array([0.0, 0.1]))
    assert info["lateral_offset"] > 0.1 and info["yaw"] - yaw0 > 0.05  # left = +y, CCW (world frame)


def test_off_road_is_explicit(env):
    env.reset(seed=3)
    terminated, info = False, {}
    for _ in range(20):
        _, _, terminated, _, info = env.step(np.array([0.0, -0.5]))
        if terminated:
            break
    assert terminated and info["off_road"] and abs(info["lateral_offset"]) > env.config.lateral_limit


def test_autopilot_completes_route_in_lane(env):
    env.reset(seed=4)
    autopilot = RouteAutopilot()
    offsets, info = [], {}
    for _ in range(400):
        _, _, terminated, _, info = env.drive(autopilot)
        offsets.append(abs(info["lateral_offset"]))
        if terminated:
            break
    assert info["arrived"] and not info["collision"]
    assert max(offsets) < 0.4


def test_reset_is_deterministic():
    a, b = TownEnv("target"), TownEnv("target")
    obs_a, _ = a.reset(seed=7)
    obs_b, _ = b.reset(seed=7)
    autopilot = RouteAutopilot()
    for _ in range(10):
        np.testing.assert_array_equal(obs_a, obs_b)
        obs_a, _, _, _, info_a = a.drive(autopilot)
        obs_b, _, _, _, info_b = b.drive(autopilot)
        np.testing.assert_array_equal(info_a["position"], info_b["position"])
