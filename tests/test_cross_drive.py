"""data.cross_drive: positive image goals taken from another drive of the town that passed the same place."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tests.conftest import compose_config
from vint_adapt.config import validate
from vint_adapt.data import ViNTDataset
from vint_adapt.data.cross_drive import NONE, CrossDriveMatches
from vint_adapt.data.sampling import TrainingVariation
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.registry import get_task
from vint_adapt.training.datamodule import ViNTDataModule

STEP = 2.0  # metres a frame


def _drive(name: str, start_x: float, frames: int, town: str | None = "line", seed: int = 0,
           heading: float = 0.0) -> Trajectory:
    """A straight drive along y = 0 from ``start_x`` (eastwards, or westwards with heading pi); each frame's
    first pixel holds the drive's seed and the next its frame index, so a goal's origin can be read back."""
    rng = np.random.default_rng(seed)
    frames_ = rng.integers(0, 256, size=(frames, 6, 7, 3), dtype=np.uint8)
    frames_[:, 0, 0, 0], frames_[:, 0, 1, 0] = seed, np.arange(frames)
    x = start_x + STEP * np.cos(heading) * np.arange(frames)
    info = {"town": town} if town else {}
    return Trajectory(name, frames_, np.stack([x, np.zeros(frames)], axis=1), np.full(frames, heading), STEP, 4.0,
                      info=info)


def test_matches_pair_frames_of_other_drives_at_the_same_place_and_heading_only() -> None:
    drives = [_drive("a", 0.0, 30, seed=1), _drive("b", 21.0, 30, seed=2),  # b starts 21 m on, 1 m off a's frames
              _drive("back", 60.0, 30, seed=3, heading=np.pi),  # the same road the other way
              _drive("elsewhere", 0.0, 30, town="other", seed=4)]  # same coordinates, another town
    matches = CrossDriveMatches(drives, radius_m=1.5)
    assert list(matches.others[0]) == [1, 2] and list(matches.others[3]) == []
    a_to_b = matches.frames[0][:, 0]
    assert (a_to_b[:10] == NONE).all()  # before b's start (21 m), nothing of b within 1.5 m
    assert all(abs(drives[1].position[f, 0] - drives[0].position[t, 0]) <= 1.0 for t, f in enumerate(a_to_b)
               if f != NONE) and (a_to_b[11:] != NONE).all()
    assert (matches.frames[0][:, 1] == NONE).all()  # the opposite heading is another lane, not this place
    assert 0 < matches.coverage() < 1


def test_cross_drive_items_take_the_other_drives_frame_ahead_with_the_same_label_and_no_action() -> None:
    drives = [_drive("a", 0.0, 40, seed=1), _drive("b", 1.0, 40, seed=2)]  # the same road, 1 m apart
    task = get_task("image")()
    plain = ViNTDataset(drives, task, seed=5)
    crossed = ViNTDataset(drives, task, seed=5, variation=TrainingVariation(cross_drive=1.0))
    seen = 0
    for index in range(len(plain)):
        sample, reference, item = plain.samples[index], plain[index], crossed[index]
        assert torch.equal(item["obs"], reference["obs"]) and torch.equal(item["actions"], reference["actions"])
        if reference["negative"]:
            continue
        goal_seed, goal_frame = int(item["goal"][0, 0, 0]), int(item["goal"][0, 0, 1])
        offset = int(reference["dist_label"])
        if goal_seed == (2 if sample.traj_index == 0 else 1):  # from the other drive
            seen += 1
            assert float(item["action_mask"]) == 0.0 and float(item["dist_label"]) == offset
            other = drives[1 - sample.traj_index]
            here = drives[sample.traj_index].position[sample.curr_time, 0]
            matched = goal_frame - offset  # the other drive's frame nearest the sample's place
            assert abs(other.position[matched, 0] - here) <= 1.0
            # its goal position, in this sample's ego frame (normalised by the metres a frame)
            assert float(item["goal_pos"][0]) == pytest.approx((other.position[goal_frame, 0] - here) / STEP)
        else:  # no drive went on that far from here: the own drive's goal stays
            assert torch.equal(item["goal"], reference["goal"])
    assert seen > 0.8 * sum(1 for i in range(len(plain)) if not plain[i]["negative"])


def test_cross_drive_needs_image_goals_and_drives_of_one_town_and_is_bounded() -> None:
    drives = [_drive("a", 0.0, 40, seed=1), _drive("b", 1.0, 40, seed=2)]
    with pytest.raises(ValueError, match="'position' goal has no meaning on another drive"):
        ViNTDataset(drives, get_task("position")(), variation=TrainingVariation(cross_drive=0.5))
    lone = [_drive("a", 0.0, 40, town=None, seed=1), _drive("b", 1.0, 40, town=None, seed=2)]
    with pytest.raises(ValueError, match=r"carry no info\['town'\]"):
        ViNTDataset(lone, get_task("image")(), variation=TrainingVariation(cross_drive=0.5))
    with pytest.raises(ValueError, match=r"data.cross_drive must be in \[0, 1\], got 2"):
        validate(compose_config("task=image_finetune", "data.cross_drive=2"))


def test_the_training_variation_is_read_from_the_data_config_and_reaches_training_items_only() -> None:
    cfg = compose_config("task=image_finetune", "data.cross_drive=0.5", "data.mirror=0.25",
                         "data.history_dropout=0.1", "data.cross_drive_radius_m=3")
    assert TrainingVariation.from_config(cfg.data) == TrainingVariation(mirror=0.25, history_dropout=0.1,
                                                                        cross_drive=0.5, cross_drive_radius_m=3.0)
    assert TrainingVariation.from_config(compose_config("task=image_finetune").data) == TrainingVariation()
    drives = [_drive("a", 0.0, 40, seed=1), _drive("b", 1.0, 40, seed=2)]
    module = ViNTDataModule(drives, drives, get_task("image")(), ViNTDataset(drives, get_task("image")()).config,
                            variation=TrainingVariation(cross_drive=1.0))
    assert module.train_set.cross_drive == 1.0 and module.train_set.cross_drive_matches is not None
    assert module.val_set.cross_drive == 0.0 and module.val_set.cross_drive_matches is None
