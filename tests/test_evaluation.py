"""Closed-loop evaluation (issue 6): controller, goals, sanity policies, determinism, CLI end to end, schema."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
import torch

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

from tests.conftest import REPO, compose_config, run_cli  # noqa: E402
from vint_adapt.evaluation.controller import (  # noqa: E402
    EGO_HALF_LENGTH,
    ControllerConfig,
    WaypointController,
    ensembled_path,
    lookahead_point,
    path_curvature,
    pursuit_steering,
)
from vint_adapt.evaluation.metrics import AGGREGATES, EpisodeResult  # noqa: E402
from vint_adapt.evaluation.runner import SUMMARY_KEYS, EvalConfig, evaluate  # noqa: E402

SHORT = dict(route_length=70.0, max_steps=60, pictures=False)
TINY_VINT = dict(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)


# --------------------------------------------------------------------------------------------- controller
def test_pursuit_straight_ahead_is_zero_steering_and_signs():
    assert pursuit_steering(np.array([5.0, 0.0])) == 0.0
    assert pursuit_steering(np.array([5.0, 1.0])) > 0  # target to the left: steer left (positive)
    assert pursuit_steering(np.array([5.0, -1.0])) < 0
    assert pursuit_steering(np.array([5.0, 1.0])) == pytest.approx(-pursuit_steering(np.array([5.0, -1.0])))


def test_pursuit_is_exact_on_a_circle_for_the_centre_bicycle():
    """A car whose centre moves on a circle of radius R, aiming at a point of it, keeps curvature 1/R.

    The centre moves along heading + beta (slip), sin(beta) = (L/2) / R: the circle is tangent to that.
    """
    radius, d = 8.5, 4.0
    beta0 = np.arcsin(EGO_HALF_LENGTH / radius)
    angle = 2 * np.arcsin(d / (2 * radius))  # chord of length d
    along = np.array([radius * np.sin(angle), radius * (1 - np.cos(angle))])  # velocity frame, left circle
    c, s = np.cos(beta0), np.sin(beta0)
    target = np.array([c * along[0] - s * along[1], s * along[0] + c * along[1]])  # heading frame
    delta = pursuit_steering(target)
    beta = np.arctan(np.tan(delta) / 2)
    assert np.sin(beta) / EGO_HALF_LENGTH == pytest.approx(1 / radius, rel=1e-9)


def test_lookahead_point_on_and_beyond_the_path():
    path = np.array([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0]])
    np.testing.assert_allclose(lookahead_point(path, 3.0), [3.0, 0.0])
    np.testing.assert_allclose(lookahead_point(path, 6.0), [6.0, 0.0])  # extended along the last segment
    assert path_curvature(path) == 0.0
    circle = np.stack([10 * np.sin(np.linspace(0, 1, 6)), 10 * (1 - np.cos(np.linspace(0, 1, 6)))], 1)
    assert path_curvature(circle) == pytest.approx(0.1, rel=1e-6)


def test_waypoint_ensembling_averages_the_overlapping_predictions_where_each_was_made():
    """Three predictions a policy step apart along the x axis, the older ones 1 m further left: the tracked path
    weighs each prediction's point for the same instant (the older ones shifted along by a step) by decay**age;
    a 2-waypoint step (half an interval a policy step) interpolates; one prediction alone is itself."""
    ahead = np.arange(6, dtype=np.float64)[:, None] * np.array([[1.0, 0.0]])  # origin + 5 waypoints, 1 m apart
    newest, older, oldest = ahead + [2.0, 0.0], ahead + [1.0, 1.0], ahead + [0.0, 2.0]
    path = ensembled_path([newest, older, oldest], np.array([2.0, 0.0]), step=1.0, decay=0.5)
    np.testing.assert_allclose(path[0], [2.0, 0.0])
    weights = np.array([1.0, 0.5, 0.25])
    for k in range(1, 4):  # every prediction reaches instants 1-3
        np.testing.assert_allclose(path[k], [2.0 + k, (weights @ [0.0, 1.0, 2.0]) / weights.sum()])
    np.testing.assert_allclose(path[4], [6.0, 0.5 / 1.5])  # the oldest prediction ends at its 5th point
    np.testing.assert_allclose(path[5], [7.0, 0.0])  # the newest alone
    half = ensembled_path([newest, older], np.array([2.0, 0.0]), step=0.5, decay=1.0)
    np.testing.assert_allclose(half[1], [(3.0 + 2.5) / 2, 0.5])
    np.testing.assert_allclose(ensembled_path([newest], np.zeros(2), 1.0, 0.5)[1:], newest[1:])

    controller = WaypointController(8.0, 2.5, ControllerConfig(waypoint_ensemble=3, waypoint_ensemble_decay=0.5))
    for k, offset in enumerate((2.0, 1.0, 0.0)):  # robot-frame predictions from poses 1 m apart along x
        controller.set_waypoints(ahead[1:] + [0.0, offset], np.array([float(k), 0.0]), 0.0)
    np.testing.assert_allclose(controller._world[1], [3.0, (weights @ [0.0, 1.0, 2.0]) / weights.sum()])
    controller.reset()
    controller.set_waypoints(ahead[1:], np.zeros(2), 0.0)
    np.testing.assert_allclose(controller._world, ahead)  # a new episode starts without the old predictions
    with pytest.raises(ValueError, match="waypoint_ensemble"):
        WaypointController(8.0, 2.5, ControllerConfig(waypoint_ensemble=0))


# --------------------------------------------------------------------------------------------- goals
def test_goal_provider_position_routing_image():
    from vint_adapt.evaluation.goals import GoalProvider
    from vint_adapt.evaluation.runner import episode_route, make_env
    from vint_adapt.geometry import sim_to_world, to_robot_frame
    from vint_adapt.registry import get_task

    settings = EvalConfig(**SHORT)
    env = make_env("test", settings)
    env.reset(seed=3, options={"route": episode_route(env.town, 3, 70.0)})
    cruise = env.config.cruise_speed
    spec = get_task("position")()
    position = GoalProvider(spec, 2.0, cruise, pace="cruise")(env)
    assert position.shape == (1, 2) and position.dtype == torch.float32
    goal_sim, heading = env.route.pose_at(env.progress + spec.goal_lead_s * cruise)  # the task's own lead
    ego, yaw = env.ego_pose()
    expected = to_robot_frame(sim_to_world(goal_sim, heading)[0], ego, yaw) / 2.0
    np.testing.assert_allclose(position[0].numpy(), expected, atol=1e-5)
    assert expected[0] > 0.9 * spec.goal_lead_s * cruise / 2.0  # ahead (the start of a route is a straight road)
    command = GoalProvider(get_task("routing")(), 2.0, cruise)(env)
    assert command.dtype == torch.int64 and command.shape == (1,)
    image = GoalProvider(get_task("image")(), 2.0, cruise)
    goal = image(env)
    assert goal.shape == (1, 3, 64, 85) and goal.dtype == torch.float32  # ImageNet-normalised
    frame = image.last_context.goal_frame
    assert frame.shape == (64, 85, 3) and frame.dtype == np.uint8 and frame.std() > 5


def test_an_image_goal_is_the_frame_the_car_would_see_there_without_traffic():
    """The goal frame shows the static map and the ego car (every recorded training goal shows the camera's own
    car), and no traffic: at the ego's own pose, with no other objects in view, it is the observation itself."""
    from vint_adapt.evaluation.goals import GoalProvider
    from vint_adapt.evaluation.runner import episode_route, make_env
    from vint_adapt.registry import get_task

    env = make_env("val", EvalConfig(traffic=False, **SHORT))
    obs, _ = env.reset(seed=3, options={"route": episode_route(env.town, 3, 70.0)})
    provider = GoalProvider(get_task("image")(), 2.0, env.config.cruise_speed, horizon_s=0.0, pace="cruise")
    position, heading = env.route.pose_at(env.progress)
    assert np.hypot(*(np.asarray(position) - env.ego.position)) < 0.05  # the car starts on the route's centre
    provider(env)
    frame = provider.last_context.goal_frame
    ego = np.all(obs == np.array(env.town.config.ego_color, np.uint8), axis=-1)
    assert ego.sum() > 4 and np.all(frame[ego] == obs[ego])  # the ego is drawn where the camera always sees it
    assert np.abs(frame.astype(int) - obs.astype(int)).mean() < 2.0


# --------------------------------------------------------------------------------------------- sanity policies
@pytest.mark.parametrize("town", ["target", "test"])
def test_oracle_scores_high_and_straight_low(town):
    oracle = evaluate(town, "oracle", EvalConfig(episodes=3, seed=1000, **SHORT))
    straight = evaluate(town, "straight", EvalConfig(episodes=3, seed=1000, **SHORT))
    assert oracle["success"] >= 0.95 and oracle["in_lane"] >= 0.9, oracle
    assert oracle["arrival_rate"] >= 2 / 3 and oracle["offroad_rate"] == 0.0
    assert straight["success"] <= oracle["success"] - 0.3, straight
    assert straight["offroad_rate"] >= 2 / 3
    assert 0.0 <= straight["in_lane"] <= 1.0


def test_policy_speed_is_the_median_step_and_a_one_off_first_call_does_not_hide_it():
    import time

    from vint_adapt.evaluation.runner import StraightPolicy

    class SlowFirstCall(StraightPolicy):  # as a traced stepper: its first call builds the graph
        calls = 0

        def plan(self, env, obs):
            SlowFirstCall.calls += 1
            time.sleep(0.5 if SlowFirstCall.calls == 1 else 0.002)
            return super().plan(env, obs)

    summary = evaluate("target", SlowFirstCall(spacing=2.0), EvalConfig(episodes=1, seed=3, **SHORT))
    assert SlowFirstCall.calls == summary["steps"] >= 10
    assert 2.0 <= summary["policy_ms"] < 50.0, summary["policy_ms"]  # the per-step speed
    assert summary["policy_ms_mean"] >= summary["policy_ms"] + 400.0 / summary["steps"]  # the mean carries the 0.5 s


def test_evaluation_is_deterministic_for_a_seed(tmp_path):
    from vint_adapt.model.vint import ViNT
    from vint_adapt.training.build import build_goal_encoder, save_model

    settings = EvalConfig(episodes=2, seed=7, **SHORT)
    volatile = ("wall_s", "policy_ms", "policy_ms_mean")
    runs = [evaluate("target", "oracle", settings, tmp_path / f"oracle{k}") for k in range(2)]
    for key in AGGREGATES:
        assert runs[0][key] == runs[1][key], key
    rows = [list(csv.DictReader(open(tmp_path / f"oracle{k}" / "episodes.csv"))) for k in range(2)]
    for a, b in zip(*rows):
        assert {k: v for k, v in a.items() if k not in volatile} == {k: v for k, v in b.items() if k not in volatile}
    # a model too (GPS goals, feature-cache stepper): same episodes, same outcome
    torch.manual_seed(0)
    model = ViNT(**TINY_VINT)
    model.set_goal_encoder(build_goal_encoder("gps", {}, model))
    path = save_model(tmp_path / "gps.pt", model, {"name": "gps", "kwargs": {}}, task="gps_adapt", goal="position",
                      waypoint_spacing=1, metric_waypoint_spacing=2.0, fps=4.0)
    short = EvalConfig(episodes=1, seed=7, route_length=60.0, max_steps=6, pictures=False)
    a, b = (evaluate("target", str(path), short) for _ in range(2))
    for key in (*AGGREGATES, "steps"):
        assert a[key] == b[key], key


# --------------------------------------------------------------------------------------------- CLI end to end
def _tiny_checkpoint(path: Path, goal: str) -> Path:
    from vint_adapt.model.vint import ViNT
    from vint_adapt.training.build import build_goal_encoder, save_model

    torch.manual_seed(0)
    model = ViNT(**TINY_VINT)
    if goal == "position":
        model.set_goal_encoder(build_goal_encoder("gps", {}, model))
        return save_model(path, model, {"name": "gps", "kwargs": {}}, task="gps_adapt", goal="position",
                          waypoint_spacing=1, metric_waypoint_spacing=2.0, fps=4.0)
    return save_model(path, model, {"name": "image", "kwargs": {}}, task="image_finetune", goal="image",
                      waypoint_spacing=1, metric_waypoint_spacing=2.0, fps=4.0)


def _check_legend_beside_map(png: Path, town: str) -> None:
    """The rollout legend sits right of the map: the map's top-left corner is the map, the panel is white."""
    from PIL import Image

    from vint_adapt.evaluation.pictures import _flat_raster
    from vint_adapt.sim.towns import get_town, load_town_config

    raster = _flat_raster(get_town(load_town_config(town))).image
    picture = np.asarray(Image.open(png).convert("RGB"))
    assert picture.shape[1] > raster.shape[1] + 100 and picture.shape[0] >= raster.shape[0]
    np.testing.assert_array_equal(picture[:12, :60], raster[:12, :60])  # no legend box over the map
    assert (picture[:, raster.shape[1]:] != 255).any()  # the legend text is in the panel


def _check_summary(summary: dict, out: Path, goal: str, town: str, episodes: int) -> None:
    assert set(SUMMARY_KEYS) <= set(summary), set(SUMMARY_KEYS) - set(summary)
    assert summary["schema"] == "vint_adapt.eval/1"
    assert summary["policy"] == "checkpoint" and summary["goal"] == goal and summary["town"] == town
    assert summary["episodes"] == episodes and summary["steps"] >= 1
    for key in AGGREGATES:
        assert isinstance(summary[key], float) and 0.0 <= summary[key] <= 1.0, key
    assert summary["steps_per_s"] > 0
    ends = summary["collision_rate"] + summary["offroad_rate"] + summary["timeout_rate"] + summary["arrival_rate"]
    assert math.isclose(ends, 1.0)  # every episode ends exactly one way
    for name in ("episodes_csv", "lane_npz", "rollout_png", "frames_png", "frames_gif", "summary_json"):
        assert Path(summary["files"][name]).is_file(), name
        assert Path(summary["files"][name]).parent == out
    _check_legend_beside_map(Path(summary["files"]["rollout_png"]), town)
    with open(out / "episodes.csv", newline="") as handle:
        reader = csv.DictReader(handle)
        assert reader.fieldnames == EpisodeResult.fields()
        rows = list(reader)
    assert len(rows) == episodes
    assert json.loads((out / "summary.json").read_text()) == json.loads(json.dumps(summary))


@pytest.mark.parametrize("goal", ["image", "position"])
def test_cli_evaluates_a_tiny_checkpoint(tmp_path, goal):
    model = _tiny_checkpoint(tmp_path / "model.pt", goal)
    run_dir = tmp_path / "run"
    proc = run_cli("task=evaluate", f"checkpoint={model if goal == 'image' else tmp_path}", "env=test",
                   "eval.episodes=1", "eval.max_steps=4", "eval.route_length=60", "logger.wandb=false",
                   f"hydra.run.dir={run_dir}", cwd=REPO, timeout=300)
    assert "][INFO] - evaluation (" in proc.stdout  # through logging: in the job log and on the console
    assert f"rollout picture: {run_dir / 'eval' / 'rollout.png'}" in proc.stdout  # the picture a user opens next
    top = json.loads((run_dir / "summary.json").read_text())
    summary = top["evaluation"]
    _check_summary(summary, run_dir / "eval", goal, "test", 1)
    assert summary["checkpoint"] == str(model) and summary["task"] in ("image_finetune", "gps_adapt")


def test_summary_schema_of_a_sanity_policy(tmp_path):
    out = tmp_path / "eval"
    summary = evaluate("test", "oracle", EvalConfig(episodes=2, seed=5, route_length=60.0, max_steps=40), out)
    assert set(SUMMARY_KEYS) <= set(summary)
    assert summary["policy"] == "oracle" and summary["goal"] == "route" and summary["checkpoint"] is None
    assert json.loads((out / "summary.json").read_text())["success"] == summary["success"]
    assert {p.name for p in out.iterdir()} == {"summary.json", "episodes.csv", "lane_samples.npz", "rollout.png",
                                               "frames.png", "frames.gif"}


def test_missing_checkpoint_is_a_clear_error(tmp_path):
    from omegaconf import OmegaConf

    from vint_adapt.evaluation.runner import evaluate_from_config

    cfg = OmegaConf.create({"task": {"kind": "evaluate"}, "env": "test", "policy": "checkpoint", "checkpoint": None,
                            "eval": {"episodes": 1}, "data": {"waypoint_spacing": 1, "image_size": [64, 85]}})
    with pytest.raises(ValueError, match="checkpoint="):
        evaluate_from_config(cfg, checkpoint=None, out_dir=tmp_path)
    cfg.checkpoint = str(tmp_path / "nope")
    with pytest.raises(FileNotFoundError, match="model"):
        evaluate_from_config(cfg, checkpoint=None, out_dir=tmp_path)


def test_a_model_drives_with_the_camera_it_was_trained_with(tmp_path):
    from vint_adapt.model.vint import ViNT
    from vint_adapt.training.build import build_goal_encoder, save_model

    torch.manual_seed(0)
    model = ViNT(**TINY_VINT)
    model.set_goal_encoder(build_goal_encoder("gps", {}, model))
    short = EvalConfig(episodes=1, seed=7, route_length=60.0, max_steps=4, pictures=True)
    for camera in ("forward", None):  # None: a file from before the option (the town's own camera, top-down)
        path = save_model(tmp_path / f"{camera}.pt", model, {"name": "gps", "kwargs": {}}, task="gps_adapt",
                          goal="position", waypoint_spacing=1, metric_waypoint_spacing=2.0, fps=4.0, camera=camera)
        summary = evaluate("val", str(path), short, tmp_path / f"eval_{camera}")
        assert summary["camera"] == (camera or "topdown") and summary["town"] == "val"
        assert (tmp_path / f"eval_{camera}" / "frames.png").is_file()


def test_run_camera_and_its_checks():
    from omegaconf import OmegaConf

    from vint_adapt.config import validate
    from vint_adapt.datasets import run_camera

    cfg = OmegaConf.create({"data": {"root": None, "towns": ["source_grid", "source_wide"], "camera": None},
                            "env": "target"})
    assert run_camera(cfg) == "topdown"
    cfg.data.camera = "forward"
    assert run_camera(cfg) == "forward"
    cfg.data.towns = []
    assert run_camera(cfg) == "forward"
    cfg.data.camera = None
    cfg.env = {**load_town_config_dict("target"), "camera": "forward"}
    cfg.data.towns = ["source_grid", cfg.env]
    with pytest.raises(ValueError, match="mix cameras"):
        run_camera(cfg)
    with pytest.raises(ValueError, match="data.camera"):
        validate(compose_config("data.camera=fisheye"))
    with pytest.raises(Exception, match="eval.goal_pace"):  # an Enum in the schema: refused at composition
        compose_config("eval.goal_pace=sprint")


def load_town_config_dict(name):
    from vint_adapt.sim.towns import load_town_config

    return load_town_config(name).to_dict()
