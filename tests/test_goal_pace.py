"""Goals 1.5 s ahead at the autopilot's pace, the autopilot as a reference policy, speed from waypoints."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import numpy as np
import pytest

from vint_adapt.evaluation.controller import ControllerConfig, WaypointController
from vint_adapt.evaluation.goals import GoalProvider
from vint_adapt.evaluation.runner import EvalConfig, episode_route, evaluate, make_env
from vint_adapt.registry import get_task
from vint_adapt.sim.autopilot import curve_speed, route_pace
from vint_adapt.sim.route import ROAD_PIECES


@pytest.fixture(scope="module")
def env():
    env = make_env("val", EvalConfig(episodes=1, pictures=False))
    env.reset(seed=4, options={"route": episode_route(env.town, 4, 300.0)})
    return env


def test_route_pace_is_slower_through_turns(env):
    route, cfg = env.route, env.config
    times = route_pace(route, cfg.cruise_speed, cfg.max_lateral_accel)
    assert times.shape == route.s.shape and times[0] == 0.0 and np.all(np.diff(times) > 0)
    rate = np.diff(times) / np.diff(route.s)  # seconds per metre
    turning = (np.abs(route.curvature[:-1]) > 0.05) & (np.abs(route.curvature[1:]) > 0.05)  # inside a turn
    assert turning.any()
    limit = curve_speed(route.curvature[:-1][turning], cfg.cruise_speed, cfg.max_lateral_accel)
    assert np.allclose(rate[turning], 1.0 / limit, rtol=0.05)  # at the curve speed inside a turn
    assert rate.min() == pytest.approx(1.0 / cfg.cruise_speed, rel=1e-6)  # cruise speed away from turns
    assert np.all(rate >= 1.0 / cfg.cruise_speed - 1e-9)


def _goal_arc(env, pace, s):
    env.progress = s  # only the route position matters to the goal's arc length
    return GoalProvider(get_task("position")(), 2.0, env.config.cruise_speed, pace=pace).goal_arc_length(env)


def test_route_pace_goal_is_nearer_where_the_road_turns(env):
    route, cruise = env.route, env.config.cruise_speed
    times = route_pace(route, cruise, env.config.max_lateral_accel)
    rate = np.diff(times) / np.diff(route.s)
    # a stretch of at least 30 m at cruise speed (nothing to brake for): both paces agree there
    free = np.flatnonzero(np.convolve(np.abs(rate - 1 / cruise) < 1e-9, np.ones(60), "valid") == 60)
    assert len(free), "the route has no free straight stretch"
    s_free = float(route.s[free[0]])
    assert _goal_arc(env, "route", s_free) == pytest.approx(_goal_arc(env, "cruise", s_free), abs=0.05)
    # in a junction turn the car drives slower, so the goal's lead in seconds covers less road than at cruise
    junction = np.flatnonzero((route.piece == ROAD_PIECES.index("junction")) & (np.abs(route.curvature) > 0.05))
    s_turn = float(route.s[junction[0]])
    ahead_route, ahead_cruise = _goal_arc(env, "route", s_turn) - s_turn, _goal_arc(env, "cruise", s_turn) - s_turn
    assert ahead_cruise == pytest.approx(get_task("position")().goal_lead_s * cruise)
    assert ahead_route < 0.75 * ahead_cruise
    with pytest.raises(ValueError, match="goal_pace"):
        GoalProvider(get_task("position")(), 2.0, cruise, pace="sprint")


def test_the_goal_lead_is_the_tasks_own_unless_eval_sets_one(env):
    """eval.goal_horizon_s=null: a position goal leads by its training window's centre (0.75 s by default) or
    its lead_s, another goal by 1.5 s; a number given to evaluation wins."""
    cruise, s = env.config.cruise_speed, 10.0
    env.progress = s

    def ahead(spec, horizon_s=None):
        return GoalProvider(spec, 2.0, cruise, horizon_s, pace="cruise").goal_arc_length(env) - s

    assert ahead(get_task("position")()) == pytest.approx(0.75 * cruise)
    assert ahead(get_task("position")(min_horizon_s=1.25, max_horizon_s=1.75)) == pytest.approx(1.5 * cruise)
    assert ahead(get_task("position")(lead_s=0.8)) == pytest.approx(0.8 * cruise)
    assert ahead(get_task("image")()) == pytest.approx(1.5 * cruise)
    assert ahead(get_task("position")(lead_s=0.8), horizon_s=2.0) == pytest.approx(2.0 * cruise)
    with pytest.raises(ValueError, match="lead_s > 0"):
        get_task("position")(lead_s=0.0)


def test_autopilot_reference_keeps_its_lane():
    summary = evaluate("val", "autopilot", EvalConfig(episodes=3, seed=1000, pictures=False))
    assert summary["policy"] == "autopilot" and summary["lane_kept_rate"] == 1.0
    assert summary["in_lane"] > 0.99 and summary["offset_abs_p95"] < 0.3
    assert summary["junction_speed_mean"] < summary["straight_speed_mean"]  # it slows into turns


def test_speed_from_waypoints():
    straight = np.stack([np.arange(1, 6) * 1.0, np.zeros(5)], axis=1)  # 1 m apart: 4 m/s at 0.25 s a step
    told = WaypointController(8.0, 2.5, ControllerConfig(speed_from_waypoints=True), waypoint_dt=0.25)
    cruise = WaypointController(8.0, 2.5, ControllerConfig(speed_from_waypoints=False), waypoint_dt=0.25)
    for controller in (told, cruise):
        controller.set_waypoints(straight, np.zeros(2), 0.0)
    assert told._speed_cap == pytest.approx(4.0) and cruise._speed_cap == pytest.approx(8.0)
    told.set_waypoints(straight * 3.0, np.zeros(2), 0.0)  # 12 m/s asked: the cruise speed still caps it
    assert told._speed_cap == pytest.approx(8.0)
