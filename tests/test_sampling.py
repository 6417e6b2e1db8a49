"""Official sample index, goal draws, action mask, determinism, and the ViNTDataset items."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

from vint_adapt.data import ViNTDataset, action_labels
from vint_adapt.data.sampling import (
    GoalDraw,
    Sample,
    SamplingConfig,
    action_mask,
    build_goals_index,
    build_samples_index,
    draw_image_goal,
    sample_rng,
)
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.registry import get_task

ANCHOR = json.loads(Path("/work/shared/anchors/vint_label_anchor.json").read_text())


def test_index_anchor():
    p = ANCHOR["index_params"]
    config = SamplingConfig(
        context_size=p["context_size"], end_slack=p["end_slack"], len_traj_pred=p["len_traj_pred"],
        waypoint_spacing=p["waypoint_spacing"], max_dist_cat=p["max_dist_cat"],
    )
    names = ["t0"]
    samples = build_samples_index([len(ANCHOR["trajectory"]["yaw"])], config)
    first_last = [[names[s.traj_index], s.curr_time, s.max_goal_dist] for s in (samples[0], samples[-1])]
    assert first_last == ANCHOR["samples_index_first_last"]
    assert len(samples) == ANCHOR["samples_index_len"]
    assert len(build_goals_index([30])) == ANCHOR["goals_index_len"]


def test_index_with_spacing_and_several_trajectories():
    config = SamplingConfig(context_size=2, len_traj_pred=3, waypoint_spacing=2, end_slack=1, max_dist_cat=20)
    samples = build_samples_index([30, 12], config)
    # traj 0: curr in [4, 30 - 1 - 6) = 4..22; traj 1: [4, 12 - 7) = 4..4
    assert [(s.traj_index, s.curr_time) for s in samples] == [(0, t) for t in range(4, 23)] + [(1, 4)]
    assert samples[0].max_goal_dist == 25 and samples[-1].max_goal_dist == 7
    goals = build_goals_index([30, 12])
    assert goals.shape == (42, 2) and goals[30].tolist() == [1, 0] and goals[-1].tolist() == [1, 11]


def test_effective_max_dist_cat_follows_official_categories():
    assert SamplingConfig(max_dist_cat=20, waypoint_spacing=3).effective_max_dist_cat == 18
    assert SamplingConfig().effective_max_dist_cat == 20


def test_image_goal_offsets_uniform_and_negatives():
    config = SamplingConfig()
    sample = Sample(traj_index=0, curr_time=10, max_goal_dist=8)
    goals_index = build_goals_index([30, 40])
    draws = [draw_image_goal(sample_rng(0, 0, i), sample, goals_index, config) for i in range(4500)]
    positives = [d for d in draws if not d.negative]
    negatives = [d for d in draws if d.negative]
    assert all(d.goal_time == 10 + d.distance and d.traj_index == 0 for d in positives)
    assert {d.distance for d in positives} == set(range(1, 9))
    assert all(d.distance == 20 for d in negatives)
    counts = np.bincount([0 if d.negative else d.distance for d in draws], minlength=9)
    assert counts.min() > 400 and counts.max() < 600  # uniform over 0..8: 500 each
    assert {d.traj_index for d in negatives} == {0, 1}  # negatives come from the whole split


def test_action_mask_official_bounds():
    config = SamplingConfig()  # exclusive bounds 0 and 10
    masks = [action_mask(GoalDraw(0, 0, False, d), config) for d in range(12)]
    assert masks == [False] + [True] * 9 + [False, False]
    assert not action_mask(GoalDraw(0, 0, True, 5), config)


def test_sample_rng_depends_on_seed_epoch_index():
    draw = lambda *k: sample_rng(*k).integers(0, 2**31, size=4).tolist()  # noqa: E731
    assert draw(1, 2, 3) == draw(1, 2, 3)
    assert len({str(draw(*k)) for k in [(1, 2, 3), (0, 2, 3), (1, 0, 3), (1, 2, 0)]}) == 4


def _coded_trajectory(traj_id: int, num_frames: int) -> Trajectory:
    """Frame t of trajectory k has every pixel equal to 50 * k + t, so items reveal which frames they used."""
    frames = np.empty((num_frames, 6, 8, 3), dtype=np.uint8)
    frames[:] = (50 * traj_id + np.arange(num_frames, dtype=np.uint8))[:, None, None, None]
    t = np.arange(num_frames, dtype=np.float64)
    heading = 0.4 + 0.05 * t
    position = np.cumsum(0.25 * np.stack([np.cos(heading), np.sin(heading)], axis=1), axis=0)
    return Trajectory(f"t{traj_id}", frames, position, heading, metric_waypoint_spacing=0.25, fps=4.0)


@pytest.fixture
def image_dataset():
    trajs = [_coded_trajectory(0, 40), _coded_trajectory(1, 30)]
    return ViNTDataset(trajs, get_task("image")(), SamplingConfig(context_size=5, len_traj_pred=5, end_slack=3), seed=7)


def test_dataset_item_shapes_and_dtypes(image_dataset):
    assert len(image_dataset) == (40 - 3 - 5 - 5) + (30 - 3 - 5 - 5)
    item = image_dataset[0]
    assert item["obs"].shape == (18, 6, 8) and item["obs"].dtype == torch.uint8
    assert item["goal"].shape == (3, 6, 8) and item["goal"].dtype == torch.uint8
    assert item["actions"].shape == (5, 4) and item["actions"].dtype == torch.float32
    for key in ("dist_label", "action_mask"):
        assert item[key].shape == () and item[key].dtype == torch.float32
    assert item["goal_pos"].shape == (2,) and item["goal_pos"].dtype == torch.float32


def test_dataset_items_follow_official_rules(image_dataset):
    negatives = 0
    for index in range(len(image_dataset)):
        item = image_dataset[index]
        sample = image_dataset.samples[index]
        traj = image_dataset.trajectories[sample.traj_index]
        base = 50 * sample.traj_index
        assert item["obs"][::3, 0, 0].tolist() == [base + sample.curr_time - 5 + k for k in range(6)]
        expected_actions, _ = action_labels(traj.position, traj.yaw, sample.curr_time, 0, 5, 1, 0.25)
        torch.testing.assert_close(item["actions"], torch.tensor(expected_actions, dtype=torch.float32))
        goal_code = int(item["goal"][0, 0, 0])
        dist, mask = float(item["dist_label"]), float(item["action_mask"])
        if dist == 20 and not item["goal_pos"].any():
            negatives += 1
            assert mask == 0.0
            continue
        assert goal_code // 50 == sample.traj_index
        assert dist == goal_code - base - sample.curr_time
        assert 1 <= dist <= sample.max_goal_dist
        assert mask == float(dist <= 9)
        assert item["goal_pos"][0] > 0  # a future pose on a gentle arc lies ahead
    assert negatives > 0


def test_dataset_determinism_and_epochs(image_dataset):
    keys = ("goal", "dist_label", "action_mask")
    first = [image_dataset[i] for i in range(len(image_dataset))]
    again = [image_dataset[i] for i in reversed(range(len(image_dataset)))][::-1]
    assert all(torch.equal(a[k], b[k]) for a, b in zip(first, again) for k in keys)
    image_dataset.set_epoch(1)
    other = [image_dataset[i] for i in range(len(image_dataset))]
    assert any(not torch.equal(a["dist_label"], b["dist_label"]) for a, b in zip(first, other))
    image_dataset.set_epoch(0)
    assert all(torch.equal(a["dist_label"], image_dataset[i]["dist_label"]) for i, a in enumerate(first))
    trajs = image_dataset.trajectories
    reseeded = ViNTDataset(trajs, get_task("image")(), SamplingConfig(end_slack=3), seed=8)
    assert any(not torch.equal(a["dist_label"], reseeded[i]["dist_label"]) for i, a in enumerate(first))


def test_set_epoch_reaches_persistent_workers(image_dataset):
    loader = DataLoader(image_dataset, batch_size=len(image_dataset), num_workers=1, persistent_workers=True)
    expected = []
    for epoch in (0, 1):
        image_dataset.set_epoch(epoch)
        expected.append(torch.stack([image_dataset[i]["dist_label"] for i in range(len(image_dataset))]))
    for epoch in (0, 1):
        image_dataset.set_epoch(epoch)
        (batch,) = list(loader)
        assert torch.equal(batch["dist_label"], expected[epoch])
    assert not torch.equal(expected[0], expected[1])


def test_perturbed_label_windows_are_left_out():
    config = SamplingConfig(context_size=2, len_traj_pred=3)
    # motion steps 10..12 were perturbed: labels of curr_time t cover steps t .. t+2
    kept = [s.curr_time for s in build_samples_index([30], config, [[(10, 12)]])]
    full = [s.curr_time for s in build_samples_index([30], config)]
    assert set(full) - set(kept) == {8, 9, 10, 11, 12}
    assert kept == [t for t in full if not (t <= 12 and t + 3 > 10)]
    # spans are per trajectory
    two = build_samples_index([30, 30], config, [[], [(10, 12)]])
    assert sum(s.traj_index == 0 for s in two) == len(full)


def test_perturbed_motion_spans_from_collector_info():
    from vint_adapt.data.sampling import perturbed_motion

    info = {"perturbations": [{"start_frame": 9, "end_frame": 12, "steering": 0.1},
                              {"start_frame": 0, "end_frame": 2, "steering": -0.1}]}
    assert perturbed_motion(info) == [(8, 11), (0, 1)]
    assert perturbed_motion({}) == []
