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
    navigator = SimpleNamespace(mode="graph", localize_with="model", tracking="window", topomap=topomap,
                                localize_every=1, episodes=[episode])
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

    # the belief filter in the loop: the same episodes, every step localised, the figures of the window rule's
    tracked = _navigate(workspace, tmp_path / "tracked", model, f"topomap={val_map}", "graph.tracking=belief",
                        "graph.belief_candidates=6")
    assert tracked["policy"] == "navigate (graph, model localisation, belief tracking)"
    assert tracked["policy_figures"]["tracking"] == "belief" and tracked["policy_figures"]["localizations"] == 32
    assert tracked["mean_route_length"] == pytest.approx(learned["mean_route_length"])

    # the frame's pixels pick the node (the head's distance to it drives the subgoal rule), every step
    pixels = _navigate(workspace, tmp_path / "pixels", model, f"topomap={val_map}", "graph.localize=pixels")
    assert pixels["policy"] == "navigate (graph, pixels localisation)"
    assert pixels["policy_figures"]["localize"] == "pixels" and pixels["policy_figures"]["localizations"] == 32
    assert 0.0 <= pixels["policy_figures"]["localized_within_2_nodes"] <= 1.0
    assert pixels["mean_route_length"] == pytest.approx(learned["mean_route_length"])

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
