"""The egocentric cameras: frame format, content, road / off-road contrast, lane lines, the forward view."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import numpy as np
import pytest

import dataclasses

from vint_adapt.sim.camera import SUPERSAMPLE, ForwardCamera, TopDownCamera, make_camera
from vint_adapt.sim.route import Route
from vint_adapt.sim.towns import get_town, load_town_config


@pytest.fixture(scope="module")
def setup():
    town = get_town(load_town_config("target"))
    camera = TopDownCamera(town)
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


@pytest.fixture(scope="module")
def forward():
    town = get_town(dataclasses.replace(load_town_config("target"), camera="forward"))
    route = Route(town, town.random_route(np.random.default_rng(1), 200.0))
    return town, make_camera(town), route


def _straight_pose(town, route, s=5.0, offset=0.0):
    lanes = [i for i in route.lanes if type(town.lane(i)).__name__ == "StraightLane" and town.lane(i).length > 30]
    lane = town.lane(lanes[0])
    return lane.position(s, offset), lane.heading_at(s)


def test_forward_view_sky_above_road_below(forward):
    town, camera, route = forward
    assert isinstance(camera, ForwardCamera)
    frame = camera.render(*_straight_pose(town, route))
    assert frame.shape == (64, 85, 3) and frame.dtype == np.uint8
    sky = frame[:8].reshape(-1, 3).mean(axis=0)
    assert sky[2] > sky[0] + 40  # blue above the horizon
    road = np.array(town.config.road_color)
    assert np.abs(frame[-4, 38:47].astype(int) - road).sum(axis=-1).mean() < 60  # the road just ahead
    line = np.array(town.config.lane_line_color)
    assert (np.abs(frame[32:].astype(int) - line).sum(axis=-1) < 120).sum() > 30  # markings in perspective


def test_forward_view_sees_a_lateral_offset(forward, setup):
    """A 0.7 m offset (what puts the body on the lane line) moves the road a pixel or two in the top-down view
    and several pixels in the forward one, up to 10 m ahead."""
    shift = {}
    for name, cam in (("forward", forward[1]), ("topdown", setup[1])):
        ahead = np.array([[3.0, 0.0], [5.0, 0.0], [10.0, 0.0]])
        shift[name] = np.abs(cam.project(ahead + [0.0, 0.7])[:, 0] - cam.project(ahead)[:, 0])
    assert np.allclose(shift["topdown"], 0.7 / 0.4)
    assert np.all(shift["forward"][:2] > 2 * shift["topdown"][:2]) and shift["forward"][2] > shift["topdown"][2]
    # and the rendered frame changes where the markings are
    town, camera, route = forward
    a = camera.render(*_straight_pose(town, route, offset=0.0)).astype(int)
    b = camera.render(*_straight_pose(town, route, offset=0.7)).astype(int)
    assert (np.abs(a - b).sum(axis=-1) > 60).sum() > 200


def test_forward_projection_matches_the_ground_samples(forward):
    _, camera, _ = forward
    ground = ~camera._is_sky
    points = np.stack([camera._fwd[ground], -camera._right[ground]], axis=1)  # robot frame: y left
    pix = camera.project(points)
    ss = SUPERSAMPLE
    v, u = np.meshgrid((np.arange(64 * ss) + 0.5) / ss, (np.arange(85 * ss) + 0.5) / ss, indexing="ij")
    expected = np.stack([u.ravel()[ground], v.ravel()[ground]], axis=1)
    assert np.allclose(pix, expected, atol=1e-6)
    assert np.isnan(camera.project(np.array([[-3.0, 0.0]]))).all()  # behind the camera


def test_forward_vehicles_have_height_and_occlude(forward):
    town, camera, route = forward
    position, heading = _straight_pose(town, route)
    ahead = lambda d: position + d * np.array([np.cos(heading), np.sin(heading)])  # noqa: E731
    empty = camera.render(position, heading).astype(int)
    near = camera.render(position, heading, [(ahead(8.0), heading, 4.5, 1.9, "vehicle")]).astype(int)
    far = camera.render(position, heading, [(ahead(20.0), heading, 4.5, 1.9, "vehicle")]).astype(int)
    covered = lambda f: np.abs(f - empty).sum(axis=-1) > 30  # noqa: E731
    assert covered(near).sum() > 2 * covered(far).sum() > 0
    assert covered(near)[:28].any()  # a box with height reaches above the road, towards the horizon
    both = camera.render(position, heading, [(ahead(20.0), heading, 4.5, 1.9, "vehicle"),
                                             (ahead(8.0), heading, 4.5, 1.9, "vehicle")]).astype(int)
    assert np.array_equal(both, near)  # the far car is hidden behind the near one
    own = camera.render(position, heading, [(position, heading, 4.5, 1.9, "ego")]).astype(int)
    assert np.array_equal(own, empty)  # the camera sits inside the ego car


def test_unknown_camera_is_a_clear_error():
    from vint_adapt.sim.camera import CAMERA_CLASSES
    from vint_adapt.sim.towns import CAMERAS

    assert set(CAMERA_CLASSES) == set(CAMERAS)  # every camera a town may name has its class
    with pytest.raises(ValueError, match="camera must be one of"):
        dataclasses.replace(load_town_config("target"), camera="fisheye")


def test_town_pictures_through_another_camera(tmp_path):
    from PIL import Image

    from vint_adapt.sim.pictures import town_pictures

    paths = town_pictures("val", tmp_path, frames=3, every=2, camera="forward")
    assert [p.name for p in paths] == ["town_val.png", "frames_val_forward.png"]
    first = np.asarray(Image.open(paths[1]).convert("RGB"))[10:30, 10:170]  # top of the first frame (x2 zoom)
    sky = first.reshape(-1, 3).mean(axis=0)
    assert sky[2] > sky[0] + 40  # the forward view's sky
    assert [p.name for p in town_pictures("val", tmp_path, frames=2, every=2)][1] == "frames_val.png"
