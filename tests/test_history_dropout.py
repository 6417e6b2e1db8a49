"""data.history_dropout: a training item's past context frames replaced by its current frame."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tests.conftest import compose_config
from vint_adapt.config import validate
from vint_adapt.data import ViNTDataset
from vint_adapt.data.sampling import TrainingVariation
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.registry import get_task
from vint_adapt.training.datamodule import ViNTDataModule


def _drive(num_frames: int = 40) -> Trajectory:
    frames = np.random.default_rng(0).integers(0, 256, size=(num_frames, 6, 7, 3), dtype=np.uint8)
    heading = 0.3 + 0.05 * np.arange(num_frames)
    steps = 0.25 * np.stack([np.cos(heading), np.sin(heading)], axis=1)
    position = np.vstack([[0.0, 0.0], np.cumsum(steps[:-1], axis=0)])
    return Trajectory("drive", frames, position, heading, metric_waypoint_spacing=0.25, fps=4.0)


def _dataset(p: float) -> ViNTDataset:
    return ViNTDataset([_drive()], get_task("image")(), seed=3, frame_offsets=[100],
                       variation=TrainingVariation(history_dropout=p))


def test_dropped_items_see_only_their_current_frame_and_keep_their_goal_and_labels() -> None:
    plain, always, half = _dataset(0.0), _dataset(1.0), _dataset(0.5)
    dropped = 0
    for index in range(len(plain)):
        reference, every, some = plain[index], always[index], half[index]
        current = reference["obs"][-3:]
        assert torch.equal(every["obs"], current.repeat(6, 1, 1))  # context 5 + current, 3 channels each
        assert set(every["obs_index"].tolist()) == {int(reference["obs_index"][-1])}
        for item in (every, some):  # the goal draw and the labels are the dropout-free item's
            for key in ("goal", "actions", "action_mask", "dist_label"):
                assert torch.equal(item[key], reference[key])
        if torch.equal(some["obs"], every["obs"]):
            dropped += 1
        else:
            assert torch.equal(some["obs"], reference["obs"])
    assert 0.3 < dropped / len(plain) < 0.7


def test_validation_items_keep_their_history_and_bad_strengths_are_named() -> None:
    module = ViNTDataModule([_drive()], [_drive()], get_task("position")(), ViNTDataset([_drive()], get_task(
        "position")()).config, variation=TrainingVariation(history_dropout=1.0))
    item = module.val_set[0]
    assert not torch.equal(item["obs"][:3], item["obs"][-3:])
    assert torch.equal(module.train_set[0]["obs"][:3], module.train_set[0]["obs"][-3:])
    with pytest.raises(ValueError, match="data.history_dropout"):
        _dataset(1.5)
    with pytest.raises(ValueError, match=r"data.history_dropout must be in \[0, 1\], got 2"):
        validate(compose_config("task=gps_frozen_encoder", "data.history_dropout=2"))
