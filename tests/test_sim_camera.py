"""The egocentric camera: frame format, content, road / off-road contrast, lane lines."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import numpy as np
import pytest

from vint_adapt.sim.camera import EgoCamera
from vint_adapt.sim.route import Route
from vint_adapt.sim.towns import get_town, load_town_config


@pytest.fixture(scope="module")
def setup():
    town = get_town(load_town_config("target"))
    camera = EgoCamera(town)
    route = Route(town, town.random_route(np.random.default_rng(1), 200.0))
    return town, camera, route


def test_frame_format_and_not_blank(setup):
    _, camera, route = setup
    position, heading = route.pose_at(10.0)
    frame = camera.render(position, heading)
    assert frame.shape == (64, 85, 3) and frame.dtype == np.uint8
    assert frame.std() > 15.0


def test_frames_change_along_route(setup):
    _, camera, route = setup
    frames = [camera.render(*route.pose_at(s)) for s in np.arange(0.0, 120.0, 6.0)]
    diffs = [np.abs(a.astype(int) - b.astype(int)).mean() for a, b in zip(frames, frames[1:])]
    assert min(diffs) > 1.0


def test_road_and_offroad_differ(setup):
    town, camera, _ = setup
    raster = camera.raster
    road = raster.image[raster.road_mask].reshape(-1, 3).mean(axis=0)
    off = raster.image[~raster.road_mask].reshape(-1, 3).mean(axis=0)
    assert np.abs(road - off).sum() > 150
    assert np.allclose(off, town.config.offroad_color, atol=12)


def test_ego_on_road_and_lane_lines_visible(setup):
    town, camera, route = setup
    lanes = [i for i in route.lanes if type(town.lane(i)).__name__ == "StraightLane" and town.lane(i).length > 25]
    lane = town.lane(lanes[0])
    frame = camera.render(lane.position(5.0, 0.0), lane.heading_at(5.0))
    ego_row, ego_col = int(0.78 * 64), 42
    road = np.array(town.config.road_color)
    assert np.abs(frame[ego_row - 10, ego_col].astype(int) - road).sum() < 60  # ahead of the ego: road
    line = np.array(town.config.lane_line_color)
    near_line = np.abs(frame.astype(int) - line).sum(axis=-1) < 120
    assert near_line.sum() > 20  # painted markings are visible


def test_vehicles_drawn(setup):
    town, camera, route = setup
    position, heading = route.pose_at(20.0)
    empty = camera.render(position, heading)
    ahead = position + 8.0 * np.array([np.cos(heading), np.sin(heading)])
    with_car = camera.render(position, heading, [(ahead, heading, 4.5, 1.9, "vehicle")])
    changed = np.abs(with_car.astype(int) - empty.astype(int)).sum(axis=-1) > 30
    assert 50 < changed.sum() < 400
