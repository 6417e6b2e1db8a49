"""Topological maps (issue 19): nodes and edges from traversals, the distance head's batched path, the saved
format, and the ``task=topomap`` recipe."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from tests.conftest import TINY, run_cli
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.data.transforms import frames_to_channels, normalize_frames
from vint_adapt.model.vint import ViNT
from vint_adapt.navigation.topomap import (SHORTCUT, TRAVERSAL, PoseDistance, ViNTDistance, add_shortcuts,
                                           load_topomap, map_nodes, node_spacing_m, save_topomap)

SMALL = dict(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)


def _drive(name: str, start_x: float, frames: int, seed: int, step: float = 2.0) -> Trajectory:
    """A straight drive east along y=0 from ``start_x``, ``step`` metres a frame, random images."""
    rng = np.random.default_rng(seed)
    x = start_x + step * np.arange(frames)
    return Trajectory(name, rng.integers(0, 255, (frames, 64, 85, 3), dtype=np.uint8),
                      np.stack([x, np.zeros(frames)], axis=1), np.zeros(frames), step, 4.0)


def test_nodes_traversal_edges_and_oracle_shortcuts() -> None:
    # two drives along the same road: the second starts 40 m ahead of the first
    trips = [_drive("a", 0.0, 41, 0), _drive("b", 40.0, 41, 1)]
    topomap = map_nodes(trips, node_every=4, context_size=1, town="line")
    assert len(topomap) == 2 * 10 and list(topomap.frame[:3]) == [1, 5, 9]
    traversal = [(s, t) for s, t, _, kind in topomap.edges if kind == TRAVERSAL]
    assert len(traversal) == 2 * 9 and all(topomap.traversal[s] == topomap.traversal[t] and t == s + 1
                                           for s, t in traversal)
    added = add_shortcuts(topomap, PoseDistance(topomap.pose, metres_per_frame=2.0), threshold=6.0)
    shortcuts = [(s, t, w) for s, t, w, kind in topomap.edges if kind == SHORTCUT]
    assert added == len(shortcuts) > 0
    for s, t, w in shortcuts:  # only nodes ahead, closer than the threshold, never a traversal edge again
        gap = topomap.pose[t, 0] - topomap.pose[s, 0]
        assert 0 < gap and w == pytest.approx(gap / 2.0) and w < 6.0 and (s, t) not in traversal
    import networkx as nx

    graph = topomap.graph()  # the end of drive b is reachable from the start of drive a only through a shortcut
    path = nx.shortest_path(graph, 0, len(topomap) - 1, weight="weight")
    assert any(graph.edges[u, v]["kind"] == SHORTCUT for u, v in zip(path, path[1:]))
    assert not nx.has_path(graph, len(topomap) - 1, 0)  # a car does not drive backwards


def test_batched_distance_head_equals_the_plain_forward() -> None:
    torch.manual_seed(0)
    model = ViNT(**SMALL).eval()
    trips = [_drive("a", 0.0, 20, 2), _drive("b", 100.0, 20, 3)]
    topomap = map_nodes(trips, node_every=3, context_size=1)
    distance = ViNTDistance(model, trips, topomap.traversal, topomap.frame)
    sources, targets = np.array([0, 2, 5, 9]), np.array([7, 1, 0, 3])
    batched = distance(sources, targets)
    with torch.no_grad():
        for k, (i, j) in enumerate(zip(sources, targets)):
            t, f = topomap.traversal[i], topomap.frame[i]
            obs = normalize_frames(frames_to_channels(trips[t].frames[f - 1:f + 1])[None])
            goal = normalize_frames(torch.from_numpy(topomap.images[j]).permute(2, 0, 1)[None])
            assert batched[k] == pytest.approx(float(model(obs, goal)[0]), abs=1e-4)


def _responsive_vint() -> ViNT:
    """A small ViNT (seed 0) whose outputs depend on its inputs: default-initialised encoders flatten them, so
    its BatchNorm statistics are drawn at random."""
    torch.manual_seed(0)
    model = ViNT(**SMALL).eval()
    with torch.no_grad():
        for module in model.modules():
            if isinstance(module, torch.nn.BatchNorm2d):
                module.running_var.uniform_(0.05, 0.2)
                module.running_mean.uniform_(-0.2, 0.2)
    return model


def test_localizer_encodes_the_context_once_with_the_plain_forward_s_result() -> None:
    from vint_adapt.navigation.localize import Localizer

    model = _responsive_vint()
    topomap = map_nodes([_drive("a", 0.0, 40, 4)], node_every=3, context_size=1)
    localizer = Localizer(model, topomap, batch_size=5)  # several chunks
    obs = normalize_frames(frames_to_channels(_drive("b", 0.0, 2, 5).frames)[None])
    nodes = np.arange(len(topomap))
    shared = localizer.distances(obs, nodes)
    with torch.no_grad():
        plain = model(obs.expand(len(nodes), -1, -1, -1), localizer.node_images)[0].reshape(-1).numpy()
    assert np.ptp(plain) > 1e-3  # the nodes are told apart
    np.testing.assert_allclose(shared, plain, rtol=1e-4, atol=1e-4)
    # from the policy stepper's tokens of the same context (its inference copy: folded BatchNorm, fast kernels)
    from vint_adapt.inference import ViNTPolicy

    stepper = ViNTPolicy(model)
    for frame in _drive("b", 0.0, 2, 5).frames:
        tokens = stepper.observe(frame)
    from_tokens = Localizer(stepper.model, topomap, batch_size=5).distances(tokens, nodes)
    np.testing.assert_allclose(from_tokens, plain, rtol=1e-3, atol=1e-3)
    # the localisation's forward is the policy's: its actions towards a candidate are the step to that node's image
    found = Localizer(stepper.model, topomap, batch_size=5).localize(tokens, around=3)
    assert set(found.candidates) == {0, 1, 2, 3, 4, 5, 6, 7} and found.towards(len(topomap) - 1) is None
    for node in (2, 7):
        dist, actions = found.towards(node)
        step_dist, step_actions = stepper.decide(localizer.node_images[node:node + 1])
        assert dist == pytest.approx(float(step_dist), abs=1e-3) and dist == pytest.approx(plain[node], abs=1e-3)
        torch.testing.assert_close(actions, step_actions, rtol=1e-3, atol=1e-3)
        assert actions.abs().max() > 1e-3


def test_saved_map_loads_back_the_same(tmp_path: Path) -> None:
    trips = [_drive("a", 0.0, 30, 4), _drive("b", 20.0, 30, 5)]
    topomap = map_nodes(trips, node_every=5, context_size=1, town="line")
    add_shortcuts(topomap, PoseDistance(topomap.pose, metres_per_frame=2.0), threshold=8.0)
    loaded = load_topomap(save_topomap(topomap, tmp_path / "map"))
    assert np.array_equal(loaded.images, topomap.images) and np.allclose(loaded.pose, topomap.pose)
    assert loaded.edges == topomap.edges and loaded.town == "line" and loaded.settings["shortcut_threshold"] == 8.0
    with pytest.raises(FileNotFoundError, match="task=topomap"):
        load_topomap(tmp_path / "nothing")


def test_topomap_recipe_maps_a_town(workspace: Path, tiny_backbone: Path, tmp_path: Path) -> None:
    common = ["task=topomap", "env=val", "data.pool_hours=0.05", "graph.node_every=16", f"paths.cache_dir={workspace / '.cache'}",
              *[o for o in TINY if o.startswith("backbone.")]]
    oracle, learned = tmp_path / "oracle", tmp_path / "learned"
    run_cli(*common, "graph.distance=oracle", f"hydra.run.dir={oracle}", cwd=workspace)
    run_cli(*common, f"checkpoint={tiny_backbone}", f"hydra.run.dir={learned}", cwd=workspace)
    for folder in (oracle, learned):
        summary = json.loads((folder / "summary.json").read_text())
        topomap = load_topomap(folder)
        assert summary["nodes"] == len(topomap) > 10 and summary["town"] == "val"
        assert summary["traversal_edges"] == topomap.kind_counts()[TRAVERSAL] > 0
    assert json.loads((oracle / "summary.json").read_text())["shortcut_edges"] > 0
    # the model's localisation on the collection's held-out drive, against the recorded poses
    figures = json.loads((learned / "summary.json").read_text())["localization"]
    assert figures["steps"] > 5 and figures["median_error_m"] >= 0 and 0 <= figures["within_10m"] <= 1
    traces = json.loads((learned / "localization.json").read_text())
    assert sum(len(t["trace"]["node"]) for t in traces.values()) == figures["steps"]
    assert figures["tracking"] == "window" and 0 <= figures["within_2_nodes"] <= 1
    # the saved map replayed again, tracking variants side by side: the window rule's figures are the recipe's
    from vint_adapt.navigation.replay import parse_variant, replay_variants

    replayed = replay_variants(learned, str(tiny_backbone), ["window", "belief:candidates=4,temperature=3"])
    for key in ("steps", "median_error_m", "within_10m", "within_2_nodes", "backward_jumps"):
        assert replayed["window"][key] == pytest.approx(figures[key])
    assert replayed["belief:candidates=4,temperature=3"]["steps"] == figures["steps"]
    collection = load_topomap(learned).settings["dataset"]  # every drive of a collection: the map's own ones too
    everything = replay_variants(learned, str(tiny_backbone), ["window"], drives=collection)["window"]
    assert everything["drives"] > figures["drives"] and everything["steps"] > figures["steps"]
    pixels = replay_variants(learned, "pixels", ["window"])["window"]  # the no-model baseline, same steps
    assert pixels["steps"] == figures["steps"] and 0 <= pixels["within_2_nodes"] <= 1
    assert parse_variant("belief:jump=0.2") == ("belief", {"jump": 0.2})
    for bad in ("belief:radius=3", "window:temperature=2"):
        with pytest.raises(ValueError, match="variant"):
            parse_variant(bad)
    lanes = tmp_path / "lanes"  # one drive along every lane: no distance model needed
    run_cli(*common, "graph.source=lanes", f"hydra.run.dir={lanes}", cwd=workspace)
    summary, topomap = json.loads((lanes / "summary.json").read_text()), load_topomap(lanes)
    assert summary["source"] == "lanes" and summary["shortcut_edges"] == 0 and summary["nodes"] == len(topomap)
    assert topomap.settings["source"] == "lanes" and topomap.town == "val"
    assert topomap.settings["spacing_m"] == 32.0  # graph.node_every 16 frames apart at 8 m/s, 4 frames a second
    assert node_spacing_m(topomap) <= 32.0  # lanes shorter than that get one node
    refused = run_cli(*common, f"hydra.run.dir={tmp_path / 'no_model'}", cwd=workspace, check=False)
    assert refused.returncode != 0 and "graph.distance=oracle" in refused.stderr


class _PositionReader(torch.nn.Module):
    """A stand-in distance head that reads positions written into the images' first pixel: predicted frames =
    metres to the goal ahead / 2 (99 when behind). Ideal, to test localisation and planning themselves."""

    context_size = 1

    @staticmethod
    def _x(images: torch.Tensor) -> torch.Tensor:
        from vint_adapt.data.transforms import IMAGENET_MEAN, IMAGENET_STD

        return ((images[:, 0, 0, 0] * IMAGENET_STD[0] + IMAGENET_MEAN[0]) * 255).round()

    def forward(self, obs_img: torch.Tensor, goal: torch.Tensor):
        gap = self._x(goal) - self._x(obs_img[:, -3:])
        return torch.where(gap >= 0, gap / 2.0, torch.full_like(gap, 99.0))[:, None], None


def _marked(trajectory: Trajectory) -> Trajectory:
    trajectory.frames[:, 0, 0, 0] = np.round(trajectory.position[:, 0]).astype(np.uint8)
    return trajectory


def test_localization_follows_a_drive_and_planning_follows_the_map() -> None:
    from vint_adapt.navigation.localize import Localizer, next_subgoal, plan, replay_localization

    topomap = map_nodes([_marked(_drive("map", 0.0, 60, 6))], node_every=4, context_size=1)
    drive = _marked(_drive("again", 1.0, 50, 7))  # the same road driven again, 1 m on, other images
    result = replay_localization(Localizer(_PositionReader(), topomap, radius=2), drive, every=2)
    assert result["steps"] == len(range(1, 50, 2)) and result["backward_jumps"] == 0.0
    # the nearest node ahead is at most one node spacing (8 m) away, and the windowed search keeps up
    assert result["within_10m"] == 1.0 and result["median_error_m"] <= 8.0
    assert all(0 <= topomap.pose[n, 0] - x <= 8.0 for n, x in
               zip(result["trace"]["node"], drive.position[result["trace"]["frame"], 0]))
    graph = topomap.graph()
    path = plan(graph, 0, len(topomap) - 1)
    assert path == list(range(len(topomap))) and plan(graph, len(topomap) - 1, 0) is None
    assert next_subgoal(path, distance_to_closest=5.0) == 0 and next_subgoal(path, distance_to_closest=1.0) == 1


def test_the_pixel_baseline_finds_the_node_that_looks_the_same_and_no_more() -> None:
    """Driven again with the map's own views (slightly noisy), comparing pixels localises every step; with views
    of their own (random images, as two look-alike roads are to each other) it cannot."""
    from vint_adapt.navigation.localize import Localizer, replay_localization
    from vint_adapt.navigation.pixel_distance import PixelDistance

    recorded = _drive("map", 0.0, 200, 6)  # 50 nodes 8 m apart: 5 of them lie within 2 spacings of a place
    topomap = map_nodes([recorded], node_every=4, context_size=1)
    noise = np.random.default_rng(1).integers(-6, 7, recorded.frames.shape)
    again = Trajectory("again", np.clip(recorded.frames + noise, 0, 255).astype(np.uint8), recorded.position.copy(),
                       recorded.yaw.copy(), 2.0, 4.0)
    localizer = Localizer(PixelDistance(context_size=1), topomap, radius=len(topomap))
    seen = replay_localization(localizer, again, every=4)
    assert seen["within_2_nodes"] == 1.0 and seen["median_error_m"] == 0.0
    unseen = replay_localization(localizer, _drive("other", 0.0, 200, 9), every=4)
    assert unseen["within_2_nodes"] < 0.3
    assert PixelDistance()(torch.zeros(2, 18, 64, 85), torch.zeros(2, 3, 64, 85))[1] is None


def test_pixel_localisation_picks_the_node_by_its_pixels_and_asks_the_head_how_far() -> None:
    """``graph.localize=pixels``: the node whose image the current frame looks like (an untrained head, which
    rates every node alike, cannot tell), with the head's distance and waypoints towards that node (the policy's
    own step to its image)."""
    from vint_adapt.inference import ViNTPolicy
    from vint_adapt.navigation.localize import Localizer
    from vint_adapt.navigation.navigate import PixelLocalizer
    from vint_adapt.navigation.pixel_distance import PixelDistance

    torch.manual_seed(0)
    recorded = _drive("map", 0.0, 80, 6)
    topomap = map_nodes([recorded], node_every=4, context_size=1)
    stepper = ViNTPolicy(ViNT(**SMALL).eval())
    head = Localizer(stepper.model, topomap)
    pixels = PixelLocalizer(head.scored_by(PixelDistance(context_size=1)), head)
    assert pixels.picker.node_images is head.node_images and pixels.picker.model is not head.model  # shared map
    for node in (3, 11):
        frame = int(topomap.frame[node])
        for image in recorded.frames[frame - 1:frame + 1]:
            tokens = stepper.observe(image)
        found = pixels.localize(tokens, None)
        assert found.node == node and list(found.candidates) == [node]
        dist, actions = found.towards(node)
        step_dist, step_actions = stepper.decide(head.node_images[node:node + 1])
        assert found.distance == dist == pytest.approx(float(step_dist), abs=1e-3)
        torch.testing.assert_close(actions, step_actions, rtol=1e-3, atol=1e-3)
        assert found.towards(node + 1) is None  # only the picked node was scored by the head
        # the stacked frames (a model with no stepper) pick the same node
        stacked = normalize_frames(frames_to_channels(recorded.frames[frame - 1:frame + 1])[None])
        assert PixelLocalizer(pixels.picker, Localizer(stepper.model, topomap)).localize(stacked, None).node == node


def test_replay_scores_the_steps_off_the_mapped_roads_apart() -> None:
    """A drive that leaves the mapped road (its second half 300 m north, where no node is) cannot be localised
    there: the replay says which share of its steps the map covers and scores those on their own."""
    from vint_adapt.navigation.localize import Localizer, map_distance, replay_localization

    topomap = map_nodes([_marked(_drive("map", 0.0, 60, 6))], node_every=4, context_size=1)
    drive = _marked(_drive("away", 1.0, 50, 7))
    drive.position[25:, 1] = 300.0
    result = replay_localization(Localizer(_PositionReader(), topomap, radius=2), drive, every=2)
    frames = np.asarray(result["trace"]["frame"])
    on = frames < 25
    assert result["on_map"] == pytest.approx(on.mean())
    assert result["on_map_within_2_nodes"] == 1.0 and result["on_map_median_error_m"] <= 8.0
    assert result["within_2_nodes"] == pytest.approx(on.mean())  # every step off the map is ~300 m out
    assert np.all(np.asarray(result["trace"]["map_distance_m"])[~on] > 290.0)
    # a node heading the other way does not cover a road: the car would be on the opposite lane
    assert map_distance(topomap, np.array([[8.0, 0.0]]), np.array([np.pi]))[0] == np.inf
    assert map_distance(topomap, np.array([[8.0, 0.0]]), np.array([0.3]))[0] == pytest.approx(2.0)  # node at x = 10 m


def _aliased_map_and_drive() -> tuple:
    """Road "alias" (500 m north, traversal 0) looks exactly like the second half of road "map" (traversal 1):
    their nodes carry the same marks, and shortcuts join them where the marks say a node lies just ahead (what
    a distance head that cannot tell the two apart adds). The drive goes along "map"."""
    alias = _drive("alias", 56.0, 30, 8)
    alias.position[:, 1] = 500.0
    topomap = map_nodes([_marked(alias), _marked(_drive("map", 0.0, 60, 6))], node_every=4, context_size=1)
    mark = topomap.images[:, 0, 0, 0].astype(float)
    add_shortcuts(topomap, lambda s, t: np.where(mark[t] >= mark[s], (mark[t] - mark[s]) / 2.0, np.inf), 6.0)
    return topomap, _marked(_drive("again", 1.0, 50, 7))


def test_belief_motion_keeps_its_mass_and_moves_forwards() -> None:
    from vint_adapt.navigation.belief import BeliefLocalizer
    from vint_adapt.navigation.localize import Localizer

    topomap, _ = _aliased_map_and_drive()
    tracker = BeliefLocalizer(Localizer(_PositionReader(), topomap), node_every=4, jump=0.2, floor=0.0)
    sources, targets, shares = tracker.moves
    assert np.allclose(np.bincount(sources, weights=shares, minlength=len(topomap)), 1.0) and (shares >= 0).all()
    start = 15  # road "map"'s node at x = 58 m: a traversal successor and shortcuts to road "alias"
    tracker.belief = np.eye(len(topomap))[start]
    tracker.predict(frames=1)
    assert tracker.belief.sum() == pytest.approx(1.0) and tracker.belief[start] == pytest.approx(0.75)
    assert tracker.belief[start + 1] == pytest.approx(0.25 * 0.8)  # along its traversal, less the jump share
    assert tracker.belief[topomap.traversal == 0].sum() == pytest.approx(0.25 * 0.2)  # across the shortcuts
    tracker.predict(frames=40)  # ten node spacings: the mass has moved on, never back
    assert tracker.belief[:start].sum() < tracker.belief[start + 1:].sum()
    with pytest.raises(ValueError, match="temperature > 0"):
        BeliefLocalizer(Localizer(_PositionReader(), topomap), node_every=4, temperature=0.0)


def test_a_followed_plan_moves_the_belief_onto_its_branch_at_a_junction() -> None:
    """Through a junction (node 2: straight on to 3, left to 5) the map's motion splits the moving belief evenly;
    following a plan that turns left sends ``plan_share`` of it left; a new episode forgets the plan."""
    from vint_adapt.navigation.belief import BeliefLocalizer
    from vint_adapt.navigation.localize import Localizer, plan
    from vint_adapt.navigation.topomap import TopoMap

    edges = [(a, b, 3.0, TRAVERSAL) for a, b in [(0, 1), (1, 2), (2, 3), (3, 4), (2, 5), (5, 6)]]
    topomap = TopoMap(np.zeros((7, 4, 5, 3), np.uint8), np.zeros(7, int), np.arange(7), np.zeros((7, 3)), edges)
    localizer = Localizer(_PositionReader(), topomap, radius=2)
    tracker = BeliefLocalizer(localizer, node_every=4, floor=0.0, plan_share=0.8)

    def moved_from_junction() -> np.ndarray:
        tracker.belief = np.eye(7)[2]
        tracker.predict(frames=1)
        return tracker.belief

    assert moved_from_junction()[[2, 3, 5]] == pytest.approx([0.75, 0.125, 0.125])
    tracker.follow(plan(localizer.graph, 0, 6))
    assert localizer._plan == [0, 1, 2, 5, 6]  # the window rule follows it too
    left = moved_from_junction()
    assert left.sum() == pytest.approx(1.0) and left[[2, 3, 5]] == pytest.approx([0.75, 0.25 * 0.1, 0.25 * 0.9])
    tracker.follow(plan(localizer.graph, 0, 4))  # re-planned straight on
    assert moved_from_junction()[[3, 5]] == pytest.approx([0.25 * 0.9, 0.25 * 0.1])
    tracker.reset()
    assert moved_from_junction()[[3, 5]] == pytest.approx([0.125, 0.125])
    with pytest.raises(ValueError, match="plan_share in"):
        BeliefLocalizer(localizer, node_every=4, plan_share=1.5)


def test_belief_scoring_the_same_moment_again_replaces_its_update() -> None:
    """A lost caller widens the search at the same step (``frames=0``): the belief is what one update over
    every node from the same prior gives, not the same view counted twice."""
    from vint_adapt.navigation.belief import BeliefLocalizer
    from vint_adapt.navigation.localize import Localizer

    topomap, drive = _aliased_map_and_drive()
    contexts = [normalize_frames(frames_to_channels(drive.frames[f - 1:f + 1])[None]) for f in (3, 5, 7)]
    twice, once = (BeliefLocalizer(Localizer(_PositionReader(), topomap), node_every=4, candidates=3)
                   for _ in range(2))
    for tracker in (twice, once):
        tracker.localize(contexts[0], None)
        tracker.localize(contexts[1], around=0, frames=2)
    twice.localize(contexts[2], around=0, frames=2)
    twice.localize(contexts[2], None, frames=0)
    once.localize(contexts[2], None, frames=2)
    assert np.allclose(twice.belief, once.belief)


def test_belief_tracking_holds_the_road_where_the_window_rule_jumps_to_its_look_alike() -> None:
    from vint_adapt.navigation.belief import tracking_localizer
    from vint_adapt.navigation.localize import Localizer, replay_localization

    topomap, drive = _aliased_map_and_drive()
    window = replay_localization(Localizer(_PositionReader(), topomap, radius=2), drive, every=2)
    belief = replay_localization(tracking_localizer(Localizer(_PositionReader(), topomap, radius=2), "belief", 4,
                                                    candidates=6), drive, every=2)
    # where the look-alike begins, the window rule takes the other road's node (a tie it breaks by node order)
    # and follows that road; the filter's prior keeps it on the road it is driving
    assert max(window["trace"]["error_m"]) > 400.0 and window["within_2_nodes"] < 0.8
    assert max(belief["trace"]["error_m"]) <= 8.0 and belief["within_2_nodes"] == 1.0
    assert belief["steps"] == window["steps"] == len(range(1, 50, 2)) and belief["backward_jumps"] == 0.0
    with pytest.raises(ValueError, match="graph.tracking must be one of"):
        tracking_localizer(Localizer(_PositionReader(), topomap), "particles", 4)


def test_a_lane_map_drives_every_lane_once_and_plans_along_the_roads() -> None:
    import networkx as nx

    from vint_adapt.geometry import sim_to_world
    from vint_adapt.navigation.topomap import lane_map
    from vint_adapt.sim.towns import get_town, resolve_town_config

    town = get_town(resolve_town_config("val"))
    views = []

    def render(position: np.ndarray, heading: float) -> np.ndarray:  # each view marked with its call's number
        views.append((np.asarray(position).copy(), heading))
        return np.full((4, 5, 3), len(views) % 256, dtype=np.uint8)

    topomap = lane_map(town, render, spacing_m=6.0, metres_per_frame=2.0)
    assert len(topomap) == len(views) and topomap.kind_counts() == {TRAVERSAL: len(topomap.edges), SHORTCUT: 0}
    assert topomap.images[:, 0, 0, 0].tolist() == [(i + 1) % 256 for i in range(len(topomap))]
    per_lane = np.bincount(topomap.traversal, minlength=len(town.lane_indices))
    for number, index in enumerate(town.lane_indices):  # evenly spaced on the centre line, the last at the end
        lane, nodes = town.lane(index), np.flatnonzero(topomap.traversal == number)
        assert per_lane[number] == max(1, round(lane.length / 6.0))
        end_xy, end_yaw = sim_to_world(np.asarray(lane.position(lane.length, 0.0)), lane.heading_at(lane.length))
        assert np.allclose(topomap.pose[nodes[-1]], [*end_xy, end_yaw])
        arcs = lane.length * np.arange(1, len(nodes) + 1) / len(nodes)
        assert topomap.frame[nodes].tolist() == np.round(arcs / 2.0).astype(int).tolist()  # frames from its start
    graph = topomap.graph()
    assert nx.is_strongly_connected(graph)  # a car can get from anywhere to anywhere, forwards
    spacing = np.array([np.linalg.norm(topomap.pose[b, :2] - topomap.pose[a, :2]) for a, b, *_ in topomap.edges])
    weights = np.array([w for _, _, w, _ in topomap.edges])
    assert np.allclose(weights * 2.0, spacing, rtol=0.02, atol=0.05)  # frames of travel, at 2 m a frame
    assert 4.0 < np.median(spacing) < 8.0
    # the shortest path between two nodes follows the town's shortest lane route
    lane_of = {index: number for number, index in enumerate(town.lane_indices)}
    route = town.random_route(np.random.default_rng(3), min_length=200.0)
    start = int(np.flatnonzero(topomap.traversal == lane_of[route[0]])[0])
    goal = int(np.flatnonzero(topomap.traversal == lane_of[route[-1]])[-1])
    path = nx.shortest_path(graph, start, goal, weight="weight")
    assert list(dict.fromkeys(topomap.traversal[path].tolist())) == [lane_of[i] for i in route]
    with pytest.raises(ValueError, match="positive node spacing"):
        lane_map(town, render, spacing_m=0.0, metres_per_frame=2.0)


def test_following_a_plan_localises_along_it_and_not_on_the_branch_beside_it() -> None:
    from vint_adapt.navigation.localize import Localizer, plan
    from vint_adapt.navigation.topomap import TopoMap

    # a junction: 0 -> 1 -> 2 (its entry) -> 3 -> 4 straight on, or 2 -> 5 -> 6 to the left
    images = np.zeros((7, 4, 5, 3), np.uint8)
    edges = [(a, b, 3.0, TRAVERSAL) for a, b in [(0, 1), (1, 2), (2, 3), (3, 4), (2, 5), (5, 6)]]
    topomap = TopoMap(images, np.zeros(7, int), np.arange(7), np.zeros((7, 3)), edges)
    localizer = Localizer(_PositionReader(), topomap, radius=2)
    assert set(localizer.candidates(2)) == {0, 1, 2, 3, 4, 5, 6}  # the map's window: both branches
    localizer.follow(plan(localizer.graph, 0, 6))
    pixels = localizer.scored_by(_PositionReader())  # a copy scores with another model, on the same plan
    for scorer in (localizer, pixels):  # radius 2 nodes either way along 0 1 2 5 6
        assert scorer.candidates(1).tolist() == [0, 1, 2, 5] and scorer.candidates(5).tolist() == [1, 2, 5, 6]
        assert set(scorer.candidates(3)) == {1, 2, 3, 4, 5}  # off the plan: the map's window again
        assert len(scorer.candidates(None)) == 7  # lost: the whole map
    localizer.follow(plan(localizer.graph, 2, 6))  # re-planned from the node reached: the nodes behind it stay
    assert localizer._plan == [0, 1, 2, 5, 6] and pixels.candidates(2).tolist() == [0, 1, 2, 5, 6]
    localizer.follow(plan(localizer.graph, 3, 4))  # a plan from off the old one: nothing behind
    assert pixels.candidates(3).tolist() == [3, 4]
    localizer.follow(None)
    assert set(pixels.candidates(1)) == {0, 1, 2, 3, 5}


def test_feature_localisation_reads_the_policy_s_own_tokens_in_frames() -> None:
    """``graph.localize=features``: each node's observation token is computed once, by the model the policy
    steps; the current frame's is the one in the stepper's context, so a frame recorded at a node scores 0 there
    and that node is found; the gap is in frames, the median traversal edge's gap being its length (4 frames)."""
    from vint_adapt.inference import ViNTPolicy
    from vint_adapt.navigation.belief import BeliefLocalizer
    from vint_adapt.navigation.feature_distance import FeatureLocalizer, traversal_scale
    from vint_adapt.navigation.localize import Localizer

    model = _responsive_vint()
    recorded = _drive("map", 0.0, 80, 6)
    topomap = map_nodes([recorded], node_every=4, context_size=1)
    stepper = ViNTPolicy(model)
    features = FeatureLocalizer(Localizer(stepper.model, topomap, radius=3), stepper.model.encode_frames, batch_size=7)
    with torch.no_grad():
        tokens = torch.nn.functional.normalize(stepper.model.encode_frames(features.node_images), dim=1)
    torch.testing.assert_close(features.node_tokens, tokens, rtol=1e-4, atol=1e-5)  # batched as one
    source, target = np.arange(len(topomap) - 1), np.arange(1, len(topomap))
    gaps = 1.0 - (tokens[source] * tokens[target]).sum(dim=1).numpy()
    assert np.median(features.frames_per_gap * gaps) == pytest.approx(4.0, rel=1e-4)
    assert features.frames_per_gap == pytest.approx(traversal_scale(topomap.edges, tokens), rel=1e-4)
    assert traversal_scale([], tokens) == 1.0
    for node in (3, 11):
        frame = int(topomap.frame[node])
        for image in recorded.frames[frame - 1:frame + 1]:
            context = stepper.observe(image)
        distances, actions = features.score(context, np.arange(len(topomap)))
        assert actions is None and distances[node] == pytest.approx(0.0, abs=1e-3)
        assert int(np.argmin(distances)) == node and np.sort(distances)[1] > 0.5
        found = features.localize(context, around=node - 1)  # the window rule: the best within 3 hops
        assert found.node == node and found.towards(node) is None  # no actions: the policy step drives
        stacked = normalize_frames(frames_to_channels(recorded.frames[frame - 1:frame + 1])[None])
        np.testing.assert_allclose(features.score(stacked, np.arange(len(topomap)))[0], distances, atol=1e-3)
        tracker = BeliefLocalizer(features, node_every=4, candidates=5)  # every node at the first call
        assert tracker.localize(context, around=None).node == node
    goal = torch.from_numpy(topomap.images[7]).permute(2, 0, 1)[None]
    assert int(np.argmin(features.distances_from_nodes(goal))) == 7
