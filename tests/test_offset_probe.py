"""Offset probe: placing the car off the lane centre, the two goal variants, the slope fit and the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from vint_adapt.evaluation.goals import GoalProvider
from vint_adapt.evaluation.offset_probe import (ANGLES, OFFSETS, OffsetScene, autopilot_reference, fit_lines, main,
                                                parse_model, probe_points, probe_policy)
from vint_adapt.evaluation.runner import episode_route, make_env
from vint_adapt.evaluation.settings import EvalConfig
from vint_adapt.model.vint import ViNT
from vint_adapt.registry import get_adapter, make_task
from vint_adapt.sim.route import ROAD_PIECES, Route
from vint_adapt.sim.towns import resolve_town_config
from vint_adapt.training.build import save_model

NORMALIZER = 2.0  # metres per normalised waypoint unit (8 m/s at 4 Hz)


@pytest.fixture(scope="module")
def scene() -> OffsetScene:
    env = make_env(resolve_town_config("val"), EvalConfig(traffic=False))
    return OffsetScene(env, context=6, step_m=2.0)


@pytest.fixture(scope="module")
def points(scene: OffsetScene) -> list:
    return probe_points(scene.env.town, 4)


def test_fit_lines_recovers_slope_intercept_and_r2() -> None:
    d = np.repeat(np.asarray(OFFSETS), 3)
    lateral = np.stack([-0.5 * d + 0.2, 0.0 * d - 0.1], axis=1)
    fit = fit_lines(d, lateral)
    assert fit["slope"] == pytest.approx([-0.5, 0.0], abs=1e-9)
    assert fit["intercept"] == pytest.approx([0.2, -0.1], abs=1e-9)
    assert fit["r2"][0] == pytest.approx(1.0)


def test_points_lie_on_straight_road_with_room_for_context_and_goal(scene: OffsetScene, points: list) -> None:
    assert len(points) == 4
    straight = ROAD_PIECES.index("straight")
    for point in points:
        scene.enter(point)
        route = scene.env.route
        window = (route.s >= point.s - 12.0) & (route.s <= point.s + 12.0)
        assert (route.piece[window] == straight).all()


def test_placed_car_sits_at_the_offset_and_its_frames_show_it(scene: OffsetScene, points: list) -> None:
    point = points[0]
    scene.enter(point)
    centre_obs = scene.env.render()
    centre = scene.frames(point, 0.0)
    assert len(centre) == 6
    assert np.array_equal(centre[-1], centre_obs)  # no traffic: the env's own frame at the point
    for offset in (-1.0, 0.5):
        scene.place(point, offset)
        assert scene.env.lateral_offset == pytest.approx(offset, abs=1e-6)  # + = left, as the route measures it
        assert scene.env.progress == pytest.approx(point.s, abs=1e-6)
        shifted = scene.frames(point, offset)
        assert np.array_equal(shifted[-1], scene.env.render())
        assert not np.array_equal(shifted[-1], centre[-1])
    # turned left of the lane on the centre line: the world yaw grows, and the car came from the right
    scene.enter(point)
    lane_yaw = scene.env.ego_pose()[1]
    scene.place(point, 0.0, 0.1)
    assert scene.env.ego_pose()[1] - lane_yaw == pytest.approx(0.1, abs=1e-9)
    assert scene.env.lateral_offset == pytest.approx(0.0, abs=1e-6)
    oldest, _ = scene.pose(point, 0.0, 0.1, back=10.0)
    scene.place(point, 0.0)
    scene.env.place_ego(oldest, scene.env.ego.heading)
    assert scene.env.lateral_offset == pytest.approx(-10.0 * np.sin(0.1), abs=1e-6)


class GoalReader:
    """A stand-in policy whose waypoints' lateral coordinate is its position goal's: it steers back to the
    centre exactly as far as the goal says, and ignores its frames."""

    normalizer = NORMALIZER

    def __init__(self) -> None:
        self.goals = GoalProvider(make_task("position"), NORMALIZER, cruise_speed=8.0)
        self.frames_seen = 0

    def reset(self, env) -> None:
        self.frames_seen = 0

    def observe(self, frame) -> None:
        self.frames_seen += 1

    def decide(self, goal):
        assert self.frames_seen == 6
        actions = torch.zeros(1, 5, 4)
        actions[0, :, 1] = goal[0, 1]
        return torch.zeros(1, 1), actions


def test_goal_variants_separate_what_the_goal_and_the_frames_carry(scene: OffsetScene, points: list) -> None:
    figures = probe_policy(GoalReader(), scene, points[:2], OFFSETS, ANGLES)
    turned = figures["heading"]
    # a goal on the centre line ~6 m ahead seen from a car turned left by a: about 6 sin(a) m to its right
    assert turned["closed_loop"]["slope"][-1] == pytest.approx(-6.0, rel=0.1)
    assert turned["vision_only"]["slope"] == pytest.approx([0.0] * 5, abs=1e-9)
    figures = figures["offset"]
    # the goal is on the centre line ahead: made at the offset pose it says "come back by d"
    assert figures["closed_loop"]["slope"] == pytest.approx([-1.0] * 5, abs=1e-3)
    assert figures["closed_loop"]["intercept"][-1] == pytest.approx(0.0, abs=1e-3)
    # made at the centre it carries nothing of the offset
    assert figures["vision_only"]["slope"] == pytest.approx([0.0] * 5, abs=1e-9)
    assert figures["closed_loop"]["samples"] == 2 * len(OFFSETS)


def test_autopilot_steers_back_as_its_critically_damped_gains_say(scene: OffsetScene, points: list) -> None:
    both = autopilot_reference(scene, points[:2], (-1.0, 0.0, 1.0), (-0.1, 0.0, 0.1))
    assert np.asarray(both["heading"]["slope"])[-1] < 0  # turned left, it steers back right
    figures = both["offset"]
    slope = np.asarray(figures["slope"])
    assert (np.diff(slope) < 0).all()  # the correction grows along the horizon
    # double pole at 1 / 4 m: after 10 m at 8 m/s the error is (1 + 2.5) e^-2.5 = 0.29 of the start
    assert slope[-1] == pytest.approx(-0.71, abs=0.1)
    assert figures["r2"][-1] > 0.99


def test_parse_model_reads_an_optional_goal_lead() -> None:
    assert parse_model("runs/a") == ("runs/a", None)
    assert parse_model("runs/a@0.75") == ("runs/a", 0.75)


def test_cli_probes_a_model_file_and_writes_json_and_picture(tmp_path) -> None:
    torch.manual_seed(0)
    model = ViNT(context_size=5, len_traj_pred=5, mha_num_attention_heads=2, mha_num_attention_layers=1)
    model.set_goal_encoder(get_adapter("gps")(token_dim=model.obs_encoding_size))
    path = save_model(tmp_path / "m" / "model.pt", model.eval(), {"name": "gps", "kwargs": {}}, goal="position",
                      metric_waypoint_spacing=2.0, waypoint_spacing=1)
    out, picture = tmp_path / "probe.json", tmp_path / "probe.png"
    assert main([f"{path}@0.75", "--town", "val", "--points", "2", "--out", str(out), "--picture", str(picture)]) == 0
    results = json.loads(out.read_text())
    figures = results["models"][f"{path}@0.75"]
    assert figures["goal"] == "position" and figures["goal_lead_s"] == 0.75 and figures["points"] == 2
    assert len(figures["offset"]["closed_loop"]["slope"]) == 5
    assert np.isfinite(figures["heading"]["vision_only"]["slope"]).all()
    assert results["autopilot"]["offset"]["slope"][-1] < -0.5
    assert picture.stat().st_size > 0


def test_a_town_drawn_in_another_look_keeps_its_roads() -> None:
    from vint_adapt.sim.camera import make_camera
    from vint_adapt.sim.town_generator import generated_town
    from vint_adapt.sim.towns import LOOK_FIELDS, get_town, with_look_of

    val, source = resolve_town_config("val"), generated_town(5)
    swapped = with_look_of(val, source)
    assert swapped.name == f"val_look_{source.name}" and swapped.layout_seed == val.layout_seed
    assert all(getattr(swapped, k) == getattr(source, k) for k in LOOK_FIELDS)
    assert swapped.grid == val.grid and swapped.lane_width == val.lane_width and swapped.vehicle_color == val.vehicle_color
    town, other = get_town(val), get_town(swapped)
    assert sorted(town.lane_info) == sorted(other.lane_info)
    pose = Route(town, episode_route(town, 1000, 150.0)).pose_at(20.0)
    for config, seen in ((val, town), (source, other)):  # the same place: the ground is the look's
        frame = make_camera(seen).render(*pose).reshape(-1, 3).astype(float)
        ground = np.abs(frame - np.asarray(config.offroad_color)).max(1) <= config.texture + 2
        assert ground.mean() > 0.3
