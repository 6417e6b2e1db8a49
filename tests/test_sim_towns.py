"""Town configs, generated road networks, route planning and the spatial lane index."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import numpy as np
import pytest
from highway_env.road.road import RoadNetwork

from vint_adapt.geometry import sim_to_world, wrap_angle
from vint_adapt.sim.roadnet import sample_lane
from vint_adapt.sim.towns import CONF_DIR, TownConfig, get_town, load_town_config

TOWNS = sorted(p.stem for p in CONF_DIR.glob("*.yaml"))


def test_all_roles_present_and_looks_separate():
    configs = {name: load_town_config(name) for name in TOWNS}
    roles = [c.role for c in configs.values()]
    assert roles.count("source") >= 3 and roles.count("target") == 1 and roles.count("test") == 1
    target = next(c for c in configs.values() if c.role == "target")
    test = next(c for c in configs.values() if c.role == "test")
    look = ("road_color", "offroad_color", "lane_line_color")
    assert all(getattr(target, k) == getattr(test, k) for k in look)  # test town: the target's look...
    assert target.layout_seed != test.layout_seed and target.grid != test.grid  # ...another layout
    for source in (c for c in configs.values() if c.role == "source"):
        assert source.road_color != target.road_color and source.offroad_color != target.offroad_color
    sources = [c for c in configs.values() if c.role == "source"]
    assert len({(c.cruise_speed, c.camera_scale) for c in sources}) == len(sources)  # different "robots"


def test_config_keys_match_dataclass():
    assert load_town_config(CONF_DIR / "target.yaml") == load_town_config("target")
    with pytest.raises(ValueError, match="unknown town config keys"):
        TownConfig.from_dict({"name": "x", "colour": [1, 2, 3]})
    with pytest.raises(FileNotFoundError, match="available"):
        load_town_config("no_such_town")
    assert TownConfig.from_dict(load_town_config("test").to_dict()) == load_town_config("test")


@pytest.mark.parametrize("name", TOWNS)
def test_lanes_connect_smoothly(name):
    town = get_town(load_town_config(name))
    assert len(town.junctions) == town.config.grid[0] * town.config.grid[1]
    for index in town.lane_indices:
        lane = town.lane(index)
        end, end_heading, _ = sample_lane(lane, np.array([lane.length]))
        assert town.successors[index], f"dead end at {index}"
        for nxt in town.successors[index]:
            start, start_heading, _ = sample_lane(town.lane(nxt), np.array([0.0]))
            assert np.linalg.norm(end - start) < 1e-6
            assert abs(wrap_angle(end_heading[0] - start_heading[0])) < 1e-6


def test_junction_commands_and_world_convention():
    town = get_town(load_town_config("target"))
    kinds = {town.lane_info[i].command for i in town.lane_indices if town.lane_info[i].choice}
    assert kinds == {"left", "right", "straight"}
    for index in town.lane_indices:
        info = town.lane_info[index]
        if info.kind != "connector":
            continue
        lane = town.lane(index)
        _, headings, _ = sample_lane(lane, np.array([0.0, lane.length]))
        yaw_change = float(wrap_angle(np.diff(sim_to_world(np.zeros((2, 2)), headings)[1])[0]))
        expected = {"left": np.pi / 2, "right": -np.pi / 2, "straight": 0.0}[info.command]
        assert abs(yaw_change - expected) < 1e-6  # left = counter-clockwise in the world frame


def test_routes_deterministic_and_connected():
    town = get_town(load_town_config("test"))
    a = town.random_route(np.random.default_rng(5), 150.0)
    b = town.random_route(np.random.default_rng(5), 150.0)
    assert a == b and town.route_length(a) >= 150.0
    for first, second in zip(a, a[1:]):
        assert second in town.successors[first]


def test_spatial_index_matches_full_scan():
    town = get_town(load_town_config("source_curvy"))
    rng = np.random.default_rng(0)
    for _ in range(300):
        index = town.lane_indices[int(rng.integers(len(town.lane_indices)))]
        lane = town.lane(index)
        s = rng.uniform(0, lane.length)
        position = lane.position(s, rng.uniform(-2.5, 2.5))
        heading = lane.heading_at(s) + rng.normal(0, 0.2)
        assert town.network.get_closest_lane_index(position, heading) == \
            RoadNetwork.get_closest_lane_index(town.network, position, heading)
