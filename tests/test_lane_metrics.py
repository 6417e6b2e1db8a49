"""Where the lane is lost: per-sample lane statistics, road pieces of a route, and their files and picture."""

from __future__ import annotations

import csv
import math
import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import numpy as np
import pytest

from vint_adapt.evaluation.metrics import LANE_KEYS, EpisodeResult, EvalMetrics, lane_statistics
from vint_adapt.evaluation.runner import EvalConfig, evaluate, read_lane_samples
from vint_adapt.sim.route import ROAD_PIECES, Route
from vint_adapt.sim.towns import get_town, load_town_config

STRAIGHT, CURVE, JUNCTION = (ROAD_PIECES.index(p) for p in ("straight", "curve", "junction"))


def test_lane_statistics_by_piece():
    offset = np.array([0.1, -0.1, 0.2, 1.0, 1.2, -2.0, 0.0, 0.0])
    body_in = np.array([1, 1, 1, 0, 0, 0, 1, 1], bool)
    centre_in = np.array([1, 1, 1, 1, 1, 0, 1, 1], bool)
    piece = np.array([STRAIGHT] * 3 + [CURVE] * 2 + [JUNCTION] * 3)
    speed = np.array([8.0, 8.0, 8.0, 5.0, 5.0, 4.0, 4.0, 7.0])
    stats = lane_statistics(offset, body_in, centre_in, piece, speed)
    assert list(stats) == list(LANE_KEYS)
    assert stats["offset_mean"] == pytest.approx(offset.mean())
    assert stats["offset_abs_mean"] == pytest.approx(np.abs(offset).mean())
    assert stats["offset_abs_p95"] == pytest.approx(np.percentile(np.abs(offset), 95))
    assert stats["straight_share"] == pytest.approx(3 / 8) and stats["junction_share"] == pytest.approx(3 / 8)
    assert stats["straight_in_lane"] == 1.0 and stats["curve_in_lane"] == 0.0
    assert stats["junction_in_lane"] == pytest.approx(2 / 3)
    assert stats["curve_centre_in_lane"] == 1.0 and stats["junction_centre_in_lane"] == pytest.approx(2 / 3)
    assert stats["curve_offset_mean"] == pytest.approx(1.1) and stats["junction_offset_mean"] == pytest.approx(-2 / 3)
    # three samples out of the lane: two in the curve, one in the junction
    assert stats["curve_loss_share"] == pytest.approx(2 / 3) and stats["junction_loss_share"] == pytest.approx(1 / 3)
    assert stats["straight_loss_share"] == 0.0
    assert stats["speed_mean"] == pytest.approx(speed.mean()) and stats["junction_speed_mean"] == pytest.approx(5.0)
    assert math.isnan(stats["curve_outward_offset"])  # no curvature given: which side is outside is unknown


def test_outward_offset_is_signed_by_the_turn():
    """A car 0.5 m right of a left turn and 0.3 m left of a right turn is wide in both (+0.4 m outward on
    average), though its signed left/right mean is -0.1 m; a straight-through junction sample does not count."""
    offset = np.array([-0.5, 0.3, 0.2, 9.0])
    curvature = np.array([0.05, -0.05, 0.04, 0.0])
    piece = np.array([CURVE, CURVE, JUNCTION, JUNCTION])
    ones = np.ones(4, bool)
    stats = lane_statistics(offset, ones, ones, piece, np.full(4, 5.0), curvature)
    assert stats["curve_offset_mean"] == pytest.approx(-0.1)
    assert stats["curve_outward_offset"] == pytest.approx(0.4)
    assert stats["junction_outward_offset"] == pytest.approx(-0.2)  # 0.2 m left in a left turn: cutting in


def test_a_piece_never_driven_has_no_figures():
    stats = lane_statistics(np.zeros(4), np.ones(4, bool), np.ones(4, bool), np.full(4, STRAIGHT), np.full(4, 8.0))
    assert stats["curve_share"] == 0.0 and math.isnan(stats["curve_in_lane"]) and math.isnan(stats["curve_offset_mean"])
    assert stats["straight_loss_share"] == 0.0  # nothing lost anywhere


def _episode(straight_offset_mean: float) -> EpisodeResult:
    return EpisodeResult(episode=0, seed=0, route_length=100.0, success=1.0, arrived=1, collision=0, off_road=0,
                         timeout=0, failure="", in_lane=1.0, centre_in_lane=1.0, progress=1.0, progress_m=100.0,
                         failure_progress_m=100.0, steps=10, sim_time=2.5, wall_s=0.1, policy_ms=1.0, lane_kept=1,
                         lane={"straight_offset_mean": straight_offset_mean})


def test_steady_offset_is_the_mean_magnitude_of_each_episodes_straight_offset():
    """Two episodes held 0.5 m left and 0.3 m right: steady offset 0.4 m, though the signed mean is 0.1 m; an
    episode that drove no straight (NaN) does not count."""
    metrics = EvalMetrics()
    assert math.isnan(metrics.compute()["straight_steady_offset"])
    for offset in (0.5, -0.3, float("nan")):
        metrics.update(_episode(offset))
    figures = metrics.compute()
    assert figures["straight_steady_offset"] == pytest.approx(0.4) and figures["success"] == 1.0
    metrics.reset()
    metrics.update(_episode(float("nan")))
    assert math.isnan(metrics.compute()["straight_steady_offset"]) and metrics.compute()["success"] == 1.0


def test_route_pieces_follow_the_lanes():
    town = get_town(load_town_config("test"))
    route = Route(town, town.random_route(np.random.default_rng(3), min_length=400.0))
    assert len(route.piece) == len(route.s)
    connector = np.array([town.lane_info[route.lanes[k]].kind == "connector" for k in route.lane_of_sample])
    assert np.array_equal(route.piece == JUNCTION, connector)
    assert np.all(np.abs(route.curvature[route.piece == STRAIGHT]) < 1e-6)
    assert np.all(np.abs(route.curvature[route.piece == CURVE]) > 1e-6)
    assert {STRAIGHT, JUNCTION} <= set(route.piece.tolist())


def test_evaluation_reports_where_the_lane_is_lost(tmp_path):
    settings = EvalConfig(episodes=3, seed=1000, pictures=False)
    oracle = evaluate("test", "oracle", settings, tmp_path / "oracle")
    straight = evaluate("test", "straight", settings, tmp_path / "straight")
    assert oracle["lane_kept_rate"] == 1.0 and oracle["offset_abs_p95"] < 0.4
    for piece in ROAD_PIECES:
        assert oracle[f"{piece}_in_lane"] == 1.0
    # driving straight: nothing lost on straights, everything lost where the road bends
    assert straight["straight_in_lane"] == 1.0 and straight["straight_loss_share"] == 0.0
    assert straight["curve_loss_share"] + straight["junction_loss_share"] == pytest.approx(1.0)
    assert straight["lane_kept_rate"] == 0.0 and straight["offset_abs_p95"] > 2.0
    # where the road bends away from a car driving straight, the car ends up on the outside of the turn
    assert straight["curve_outward_offset"] > 0.5 and abs(oracle["curve_outward_offset"]) < 0.15
    # the per-step file holds each episode's samples; the per-episode rows are their statistics
    samples = read_lane_samples(tmp_path / "straight" / "lane_samples.npz")
    rows = list(csv.DictReader(open(tmp_path / "straight" / "episodes.csv")))
    assert len(samples) == len(rows) == 3
    for lane, row in zip(samples, rows):
        assert float(row["in_lane"]) == pytest.approx(lane["body_in"].mean())
        assert float(row["offset_mean"]) == pytest.approx(lane["offset"].mean(), abs=1e-6)
        assert int(row["lane_kept"]) == int(lane["centre_in"].all())
        assert np.all(np.diff(lane["progress"]) > -1e-3)  # progress along the route never runs backwards
    pooled = np.concatenate([lane["offset"] for lane in samples])
    assert straight["offset_mean"] == pytest.approx(pooled.mean(), abs=1e-6)
    # the steady offset is the mean |per-episode straight offset| of the rows; the oracle holds almost none
    assert straight["straight_steady_offset"] == pytest.approx(
        np.nanmean([abs(float(row["straight_offset_mean"])) for row in rows]), abs=1e-6)
    assert oracle["straight_steady_offset"] < 0.1


def test_lateral_offset_picture(tmp_path):
    from vint_adapt.evaluation.pictures import main

    settings = EvalConfig(episodes=1, seed=1001, pictures=False, route_length=60.0)
    for policy in ("oracle", "straight"):
        evaluate("test", policy, settings, tmp_path / policy)
    out = tmp_path / "offsets.png"
    assert main(["--episode", "0", "--out", str(out), "--lane-width", "3.4",
                 f"oracle={tmp_path / 'oracle'}", f"straight={tmp_path / 'straight'}"]) == 0
    assert out.stat().st_size > 10_000
    with pytest.raises(ValueError, match="episode 3 not evaluated"):
        main(["--episode", "3", "--out", str(out), f"oracle={tmp_path / 'oracle'}"])
