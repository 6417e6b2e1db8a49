"""Navigating a topological map (issue 19): the pose reference, the subgoal rule in closed loop, the
``task=navigate`` recipe with its baselines and its errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import TINY, run_cli
from vint_adapt.navigation.navigate import nearest_node
from vint_adapt.navigation.topomap import TopoMap

BACKBONE = [o for o in TINY if o.startswith("backbone.")]


def test_nearest_node_prefers_the_same_driving_direction() -> None:
    # two lanes of one road, 3 m apart, driven in opposite directions, nodes every 10 m
    x = np.arange(0.0, 50.0, 10.0)
    pose = np.concatenate([np.stack([x, np.zeros(5), np.zeros(5)], 1), np.stack([x, np.full(5, 3.0), np.full(5, np.pi)], 1)])
    topomap = TopoMap(np.zeros((10, 2, 2, 3), np.uint8), np.repeat([0, 1], 5), np.tile(np.arange(5), 2), pose)
    assert nearest_node(topomap, np.array([21.0, 2.5]), 0.0) == 2  # nearer to node 7, but heading east
    assert nearest_node(topomap, np.array([21.0, 0.5]), np.pi) == 7
    assert nearest_node(topomap, np.array([21.0, 2.5]), 0.0, nodes=np.array([6, 7, 8])) == 7  # none aligned


@pytest.fixture(scope="module")
def val_map(workspace: Path, tmp_path_factory) -> Path:
    """An oracle-linked map of the val town (the same collection as the topomap recipe's test)."""
    folder = tmp_path_factory.mktemp("nav") / "map"
    run_cli("task=topomap", "env=val", "data.pool_hours=0.05", "graph.node_every=8", "graph.distance=oracle",
            f"paths.cache_dir={workspace / '.cache'}", *BACKBONE, f"hydra.run.dir={folder}", cwd=workspace)
    return folder


def _navigate(workspace: Path, folder: Path, *overrides: str) -> dict:
    run_cli("task=navigate", "env=val", *BACKBONE, "eval.episodes=2", "eval.route_length=120", "eval.max_steps=16",
            "eval.pictures=false", "eval.stop_on_failure=false", f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={folder}", *overrides,
            cwd=workspace)
    return json.loads((folder / "summary.json").read_text())["evaluation"]


def test_localisation_is_scored_in_metres_so_spurious_shortcuts_do_not_count(val_map: Path) -> None:
    """A map whose distance head links every node to every other puts any node one hop from the truth; the
    figure measures the localised node's recorded pose against the truly nearest one's instead."""
    from types import SimpleNamespace

    import networkx as nx

    from vint_adapt.navigation.navigate import NavigationPolicy
    from vint_adapt.navigation.topomap import SHORTCUT, load_topomap, node_spacing_m

    topomap = load_topomap(val_map)
    spacing = node_spacing_m(topomap)
    assert 8.0 <= spacing <= 30.0  # a node every 8 frames at a cruise of 1-3.5 m a frame
    xy = topomap.pose[:, :2]
    pairs = [(a, b) for a in range(len(topomap)) for b in range(len(topomap))]
    near = [(a, b) for a, b in pairs if 0 < np.linalg.norm(xy[a] - xy[b]) <= 2 * spacing][:3]
    far = [(a, b) for a, b in pairs if np.linalg.norm(xy[a] - xy[b]) > 4 * spacing][:5]
    assert len(near) == 3 and len(far) == 5
    for a, b in far:  # spurious shortcuts: each far node one hop from the true one
        topomap.edges.append((a, b, 1.0, SHORTCUT))
    assert all(nx.shortest_path_length(topomap.graph().to_undirected(), a, b) == 1 for a, b in far)
    steps = near + far  # (localised node, truly nearest node) per step
    errors = [float(np.linalg.norm(xy[a] - xy[b])) for a, b in steps]
    episode = {"goal_node": 0, "true_goal_node": 0, "goal_node_error_m": 0.0, "route_length": 100.0,
               "positions": [np.zeros(2), np.ones(2)], "node": [a for a, _ in steps], "true_node": [b for _, b in steps],
               "node_error_m": errors, "node_spacing_m": spacing, "localize_ms": [1.0]}
    navigator = SimpleNamespace(mode="graph", localize_with="model", goal_localize_with="model", tracking="window",
                                topomap=topomap, localize_every=1, episodes=[episode])
    figures = NavigationPolicy.figures(navigator, [SimpleNamespace(arrived=0)])
    assert figures["localized_within_2_nodes"] == pytest.approx(3 / 8)  # the far ones do not count
    assert figures["localization_error_m"] == pytest.approx(float(np.median(errors)))
    assert figures["steps"] == 8


def test_navigate_recipe_localises_plans_and_reports(workspace: Path, tiny_backbone: Path, val_map: Path,
                                                      tmp_path: Path) -> None:
    model = f"checkpoint={tiny_backbone}"
    # the pose reference searching the whole map finds the truly nearest node at every step (the measurement
    # agrees with itself); the untrained tiny model leaves the road, so the windowed search may lose it
    oracle = _navigate(workspace, tmp_path / "oracle", model, f"topomap={val_map}", "graph.localize=oracle",
                       "graph.radius=1000")
    figures = oracle["policy_figures"]
    assert oracle["episodes"] == 2 and oracle["policy"] == "navigate (graph, oracle localisation)"
    assert figures["steps"] == 32 and figures["localized_within_2_nodes"] == 1.0
    assert figures["localization_error_m"] == 0.0
    assert figures["goal_node_correct"] == 1.0 and figures["goal_node_error_m"] >= 0.0
    assert 0.0 <= figures["spl"] <= oracle["arrival_rate"] + 1e-9

    learned = _navigate(workspace, tmp_path / "learned", model, f"topomap={val_map}", "eval.pictures=true",
                        "graph.localize_every=4")
    assert learned["policy"] == "navigate (graph, model localisation)"
    assert learned["policy_figures"]["steps"] == 32 and learned["policy_figures"]["localizations"] == 2 * 16 // 4
    from PIL import Image

    picture = Image.open(learned["files"]["navigation_png"])  # the map, the driven path, the localisation trace
    assert picture.width > 400 and len(set(picture.convert("RGB").getdata())) > 10
    assert 0.0 <= learned["policy_figures"]["localized_within_2_nodes"] <= 1.0
    assert learned["policy_figures"]["localization_error_m"] >= 0.0
    assert learned["policy_figures"]["localize_ms"] > 0

    # the belief filter in the loop, its motion along the plan: the same episodes, every step localised, the
    # figures of the window rule's; the goal's node found by the route end's pose while the head localises the car
    tracked = _navigate(workspace, tmp_path / "tracked", model, f"topomap={val_map}", "graph.tracking=belief",
                        "graph.belief_candidates=6", "graph.goal_localize=oracle", "graph.follow_plan=true")
    assert tracked["policy"] == "navigate (graph, model localisation, belief tracking)"
    assert learned["policy_figures"]["goal_localize"] == "model"
    assert tracked["policy_figures"]["goal_localize"] == "oracle"
    assert tracked["policy_figures"]["goal_node_correct"] == 1.0
    assert tracked["policy_figures"]["tracking"] == "belief" and tracked["policy_figures"]["localizations"] == 32
    assert tracked["mean_route_length"] == pytest.approx(learned["mean_route_length"])

    # the frame's pixels pick the node (the head's distance to it drives the subgoal rule), every step
    pixels = _navigate(workspace, tmp_path / "pixels", model, f"topomap={val_map}", "graph.localize=pixels")
    assert pixels["policy"] == "navigate (graph, pixels localisation)"
    assert pixels["policy_figures"]["localize"] == "pixels" and pixels["policy_figures"]["localizations"] == 32
    assert 0.0 <= pixels["policy_figures"]["localized_within_2_nodes"] <= 1.0
    assert pixels["mean_route_length"] == pytest.approx(learned["mean_route_length"])

    # the policy's own frame tokens localise (no forward per candidate), inside the belief filter; the goal's
    # node by the same tokens
    features = _navigate(workspace, tmp_path / "features", model, f"topomap={val_map}", "graph.localize=features",
                         "graph.tracking=belief")
    assert features["policy"] == "navigate (graph, features localisation, belief tracking)"
    assert features["policy_figures"]["localize"] == features["policy_figures"]["goal_localize"] == "features"
    assert features["policy_figures"]["localizations"] == 32
    assert 0.0 <= features["policy_figures"]["localized_within_2_nodes"] <= 1.0
    assert features["mean_route_length"] == pytest.approx(learned["mean_route_length"])

    # the official single-path deployment: a chain along each route (>= 120 m: a node every 16 m and the end)
    chain = _navigate(workspace, tmp_path / "chain", model, "graph.mode=route", "graph.localize=oracle")
    assert chain["policy"] == "navigate (route, oracle localisation)"
    assert 9 <= chain["policy_figures"]["nodes"] <= chain["mean_route_length"] * 2 / 16 + 2
    assert chain["policy_figures"]["goal_node_correct"] == 1.0  # the chain ends at the goal

    direct = _navigate(workspace, tmp_path / "direct", model, "graph.mode=direct")
    assert direct["policy"] == "navigate (direct)" and "localized_within_2_nodes" not in direct["policy_figures"]
    # the same episodes (routes) for every variant
    assert direct["mean_route_length"] == pytest.approx(oracle["mean_route_length"])


def test_navigate_refuses_what_it_cannot_drive(workspace: Path, tiny_backbone: Path, val_map: Path,
                                               tmp_path: Path) -> None:
    common = ["task=navigate", *BACKBONE, "eval.episodes=1", f"paths.cache_dir={workspace / '.cache'}"]
    no_map = run_cli(*common, "env=val", f"checkpoint={tiny_backbone}", f"hydra.run.dir={tmp_path / 'a'}",
                     cwd=workspace, check=False)
    assert no_map.returncode != 0 and "topomap=" in no_map.stderr and "graph.mode=direct" in no_map.stderr
    other_town = run_cli(*common, "env=test", f"checkpoint={tiny_backbone}", f"topomap={val_map}",
                         f"hydra.run.dir={tmp_path / 'b'}", cwd=workspace, check=False)
    assert other_town.returncode != 0 and "maps town 'val'" in other_town.stderr


# -- exploration (issue 19, item 6) ---------------------------------------------------------------------------
def test_candidates_are_grounded_along_their_bearing_and_chosen_towards_the_goal() -> None:
    import torch

    from vint_adapt.navigation.explore import choose, ground_candidates

    # the car at (10, 0) facing north; waypoints (normalised, x forward, y left) ahead, left, ahead, ahead
    actions = torch.zeros(4, 5, 4)
    actions[0, -1, :2] = torch.tensor([1.0, 0.0])
    actions[1, -1, :2] = torch.tensor([0.0, 1.0])
    actions[2:, -1, :2] = torch.tensor([1.0, 0.0])
    distances = np.array([5.0, 5.0, 1.0, 30.0])  # frames; 2 m a frame
    estimates = ground_candidates(distances, actions, 0.5, 2.0, np.array([10.0, 0.0]), np.pi / 2)
    np.testing.assert_allclose(estimates, [[10.0, 10.0], [0.0, 0.0], [10.0, 2.0], [10.0, 60.0]], atol=1e-9)
    best, scores = choose(distances, estimates, np.array([0.0, 50.0]), 2.0, (4.0, 16.0))
    assert best == 0  # 10 m to drive + 41.2 m left, against 10 + 50 for the left one
    assert scores[0] == pytest.approx(10.0 + np.hypot(10.0, 40.0)) and scores[1] == pytest.approx(60.0)
    assert np.isinf(scores[2]) and np.isinf(scores[3])  # already there; beyond what the head can reach
    assert choose(distances[2:], estimates[2:], np.zeros(2), 2.0, (4.0, 16.0))[0] is None
    # the heuristic's weight trades the drive against the approach: with none, the nearer of the two wins a tie
    assert choose(distances[:2], estimates[:2], np.array([0.0, 50.0]), 2.0, (4.0, 16.0), heuristic_weight=0.0)[0] == 0


def test_image_bank_proposes_the_frames_most_alike_and_leaves_out_the_route() -> None:
    from types import SimpleNamespace

    from vint_adapt.navigation.explore import ImageBank

    rng = np.random.default_rng(0)
    images = rng.integers(0, 255, (6, 8, 8, 3), dtype=np.uint8)
    pose = np.array([[0.0, 0, 0], [100, 0, 0], [200, 0, 0], [0, 100, 0], [100, 100, 0], [200, 100, 0]])
    bank = ImageBank(TopoMap(images, np.zeros(6, int), np.arange(6), pose), pool=1, exclude_route_m=10.0)
    route_along_y0 = SimpleNamespace(route_polyline=lambda: np.stack([np.linspace(0, 200, 81), np.zeros(81)], 1))
    frame = images[4].copy()
    frame[0, 0] = 0  # not quite the same frame
    bank.reset(SimpleNamespace(route_polyline=lambda: np.array([[1000.0, 1000.0]])))  # a route far from all
    assert np.array_equal(bank.propose(frame, 1)[0], images[4]) and len(bank.propose(frame, 0)) == 6
    bank.reset(route_along_y0)  # nodes 0-2 lie on it
    proposed = bank.propose(images[1], 0)
    assert len(proposed) == 3 and not any(np.array_equal(p, images[1]) for p in proposed)
    with pytest.raises(ValueError, match="within 500.0 m of the route"):
        ImageBank(bank.bank, exclude_route_m=500.0).reset(route_along_y0)
    with pytest.raises(ValueError, match="no nodes"):
        ImageBank(TopoMap(images[:0], np.zeros(0, int), np.zeros(0, int), np.zeros((0, 3))))


def test_reroute_turns_a_wrong_turn_into_a_detour() -> None:
    from vint_adapt.evaluation.runner import episode_route
    from vint_adapt.sim.env import TownEnv

    def turned_off(reroute: bool):
        env = TownEnv("val", traffic=False, max_steps=None, terminate_off_road=False, reroute=reroute)
        env.reset(seed=3, options={"route": episode_route(env.town, 1003, 200.0)})
        route, first_length = list(env.route.lanes), env.route.length
        # the first junction offering a choice: the branch the route does not take
        at = next(i for i, lane in enumerate(route[:-1]) if len(env.town.successors[lane]) > 1)
        other = next(lane for lane in env.town.successors[route[at]] if lane != route[at + 1])
        lane = env.town.lane(other)
        env.place_ego(lane.position(lane.length - 0.5, 0.0), lane.heading_at(lane.length - 0.5))
        info = env.step(np.zeros(2))[-1]
        return env, info, other, first_length

    env, info, other, first_length = turned_off(reroute=True)
    assert info["reroutes"] == 1 and env.route.lanes[0] == other and not info["off_road"]
    assert info["route_length"] == pytest.approx(first_length)
    remaining = env.route.length - env.progress
    assert info["progress"] == pytest.approx(first_length - remaining)
    assert env.route.lanes[-1] == env.town.shortest_route(other, env.route.lanes[-1])[-1]
    _, plain, _, _ = turned_off(reroute=False)  # without it the same turn leaves the road
    assert plain["reroutes"] == 0 and plain["off_road"]
    # off every lane (the middle of a block) is leaving the road either way
    env.place_ego(env.ego.position + np.array([0.0, 25.0]), env.ego.heading)
    info = env.step(np.zeros(2))[-1]
    assert info["reroutes"] == 1 and info["off_road"]
    with pytest.raises(ValueError, match="fixed goal"):
        TownEnv("val", auto_extend_route=True, reroute=True)


def test_explore_recipe_grounds_proposals_grows_a_graph_and_reports(workspace: Path, tiny_backbone: Path,
                                                                    val_map: Path, tmp_path: Path) -> None:
    from vint_adapt.navigation.topomap import load_topomap

    run_cli("task=explore", "env=val", *BACKBONE, f"checkpoint={tiny_backbone}", f"topomap={val_map}",
            "eval.episodes=2", "eval.route_length=120", "eval.max_steps=16", "eval.stop_on_failure=false",
            "explore.decide_every=4", "explore.candidates=5", "explore.exclude_route_m=0",
            f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={tmp_path / 'explore'}", cwd=workspace)
    summary = json.loads((tmp_path / "explore" / "summary.json").read_text())["evaluation"]
    figures = summary["policy_figures"]
    assert summary["policy"] == "explore" and summary["settings"]["reroute"] is True
    assert figures["proposer"] == "ImageBank" and figures["candidates"] == 5
    assert 4 <= figures["decisions_per_episode"] <= 16  # at least every 5th step of 16
    assert 0.0 <= figures["reachable_share"] <= 1.0 and figures["explored_nodes"] == 2 * 2  # steps 0 and 8
    assert summary["reroutes"] >= 0 and 0.0 <= figures["spl"] <= summary["arrival_rate"] + 1e-9
    explored = load_topomap(summary["files"]["explored_map"])  # the graph it grew, ready for task=navigate
    assert explored.town == "val" and len(explored) == 2 and explored.kind_counts() == {"traversal": 1, "shortcut": 0}
    assert Path(summary["files"]["exploration_png"]).is_file()
    # the same episodes as the map's navigator (the routes do not depend on the policy)
    direct = _navigate(workspace, tmp_path / "direct", f"checkpoint={tiny_backbone}", "graph.mode=direct")
    assert summary["mean_route_length"] == pytest.approx(direct["mean_route_length"])


def test_a_registered_proposer_drives_the_explorer(tiny_backbone: Path) -> None:
    """The seam for other subgoal sources (e.g. a diffusion model): a registered proposer's images are
    grounded and driven to, and the policy asks it for ``explore.candidates`` of them."""
    from vint_adapt.evaluation.runner import evaluate, make_policy
    from vint_adapt.evaluation.settings import EvalConfig
    from vint_adapt.navigation.explore import ExplorationPolicy
    from vint_adapt.registry import PROPOSERS, register_proposer
    from vint_adapt.sim.towns import resolve_town_config

    class Repeat:
        """Proposes the current frame, shifted a little, ``count`` times."""

        def __init__(self) -> None:
            self.calls: list[int] = []

        def reset(self, env) -> None:
            self.calls.clear()

        def propose(self, frame: np.ndarray, count: int) -> np.ndarray:
            self.calls.append(count)
            return np.stack([np.roll(frame, 2 * k, axis=0) for k in range(count)])

    register_proposer("repeat_for_test")(lambda bank, settings: Repeat())
    assert "repeat_for_test" in PROPOSERS.available() and "bank" in PROPOSERS.available()
    town = resolve_town_config("val")
    settings = EvalConfig(episodes=1, max_steps=12, route_length=120.0, pictures=False, stop_on_failure=False,
                          reroute=True)
    proposer = PROPOSERS.get("repeat_for_test")(None, None)
    policy, _ = make_policy(str(tiny_backbone), town, settings, policy_class=ExplorationPolicy, proposer=proposer,
                            candidates=3, decide_every=3, reach_frames=(-np.inf, np.inf))
    summary = evaluate(town, policy, settings)
    assert proposer.calls and set(proposer.calls) == {3}
    decisions = policy.episodes[0]["decisions"]
    assert len(decisions) == len(proposer.calls) and all(d["reachable"] == 3 for d in decisions)
    assert summary["policy_figures"]["reachable_share"] == 1.0
    with pytest.raises(Exception, match="bank"):
        PROPOSERS.get("no_such_proposer")
    with pytest.raises(ValueError, match="low < high"):
        make_policy(str(tiny_backbone), town, settings, policy_class=ExplorationPolicy, proposer=proposer,
                    reach_frames=(8.0, 4.0))


def test_explore_refuses_what_it_cannot_run(workspace: Path, tiny_backbone: Path, tmp_path: Path) -> None:
    common = ["task=explore", "env=val", *BACKBONE, "eval.episodes=1", f"checkpoint={tiny_backbone}",
              f"paths.cache_dir={workspace / '.cache'}"]
    no_bank = run_cli(*common, f"hydra.run.dir={tmp_path / 'a'}", cwd=workspace, check=False)
    assert no_bank.returncode != 0 and "topomap=" in no_bank.stderr
    unknown = run_cli(*common, "explore.proposer=dreams", f"hydra.run.dir={tmp_path / 'b'}", cwd=workspace,
                      check=False)
    assert unknown.returncode != 0 and "dreams" in unknown.stderr and "bank" in unknown.stderr


def test_the_route_chain_picture_draws_the_episode_whose_chain_is_kept(tmp_path: Path) -> None:
    from types import SimpleNamespace

    from vint_adapt.navigation.navigate import NavigationPolicy
    from vint_adapt.navigation.topomap import chain_map
    from vint_adapt.sim.towns import get_town, resolve_town_config

    def episode(nodes: int) -> dict:
        return {"positions": [np.zeros(2), np.ones(2)], "first_plan": list(range(nodes)), "node": list(range(nodes))}

    # route mode records a chain per episode and keeps the last: here the first route's was the longer one
    last_chain = chain_map(np.zeros((3, 4, 5, 3), np.uint8), np.array([[0, 0, 0], [6, 0, 0], [12, 0, 0]]), 3,
                           "val", {})
    navigator = SimpleNamespace(mode="route", name="navigate (route, oracle localisation)", topomap=last_chain,
                                episodes=[episode(9), episode(3)])
    files = NavigationPolicy.pictures(navigator, get_town(resolve_town_config("val")), tmp_path)
    assert Path(files["navigation_png"]).is_file()
    navigator.mode, navigator.episodes = "graph", [episode(3), episode(9)]  # one map for all: the first is drawn
    assert Path(NavigationPolicy.pictures(navigator, get_town(resolve_town_config("val")), tmp_path)
                ["navigation_png"]).is_file()
