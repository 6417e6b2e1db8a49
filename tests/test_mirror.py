"""Left-right mirroring of training samples (data.mirror): a mirrored left turn is the right turn seen flipped."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tests.conftest import compose_config
from vint_adapt.data import ViNTDataset
from vint_adapt.data.sampling import TrainingVariation
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.model.feature_cache import compute_frame_features
from vint_adapt.registry import get_task
from vint_adapt.tasks.base import TaskSpec
from vint_adapt.training.datamodule import ViNTDataModule

FPS, STEP = 4.0, 0.25
H, W = 6, 7


def _arc(turn_per_frame: float, frames: np.ndarray, name: str = "arc") -> Trajectory:
    """A drive whose heading changes by ``turn_per_frame`` rad per frame (positive: left), with ``frames``."""
    num_frames = len(frames)
    heading = 0.3 + turn_per_frame * np.arange(num_frames)
    steps = STEP * np.stack([np.cos(heading), np.sin(heading)], axis=1)
    position = np.vstack([[0.0, 0.0], np.cumsum(steps[:-1], axis=0)])
    return Trajectory(name, frames, position, heading, metric_waypoint_spacing=STEP, fps=FPS)


def _reflected(traj: Trajectory) -> Trajectory:
    """The same drive in a mirror world (y -> -y): a left turn becomes a right turn; its frames flipped."""
    return Trajectory(traj.name, np.ascontiguousarray(traj.frames[:, :, ::-1]), traj.position * [1.0, -1.0],
                      -traj.yaw, metric_waypoint_spacing=traj.metric_waypoint_spacing, fps=traj.fps)


def _frames(num_frames: int = 40, seed: int = 0, size: tuple[int, int] = (H, W)) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, size=(num_frames, *size, 3), dtype=np.uint8)


@pytest.mark.parametrize("task_name", ["position", "routing", "image"])
def test_a_mirrored_left_turn_is_the_right_turn_seen_flipped(task_name: str) -> None:
    left = _arc(0.08, _frames())
    mirrored = ViNTDataset([left], get_task(task_name)(), seed=3, variation=TrainingVariation(mirror=1.0))
    right = ViNTDataset([_reflected(left)], get_task(task_name)(), seed=3)
    assert len(mirrored) == len(right) > 10
    turning = 0
    for index in range(len(right)):
        a, b = mirrored[index], right[index]
        assert a.keys() == b.keys()
        for key in a:
            torch.testing.assert_close(a[key], b[key], msg=f"{task_name} item {index}: {key}")
        turning += bool(b["actions"][-1, 1] < -0.05)  # the reflected drive's waypoints bend right
    assert turning > len(right) // 2
    if task_name == "routing":  # the commands really were swapped, not left alone
        from vint_adapt.tasks.routing import LEFT, RIGHT

        commands = {int(mirrored[i]["goal"]) for i in range(len(mirrored))}
        assert RIGHT in commands and LEFT not in commands  # the left turn, mirrored, asks for right only


def test_mirroring_is_drawn_per_item_and_leaves_the_goal_draws_alone() -> None:
    traj = _arc(0.05, _frames(60))
    plain = ViNTDataset([traj], get_task("position")(), seed=5)
    half = ViNTDataset([traj], get_task("position")(), seed=5, variation=TrainingVariation(mirror=0.5))
    flipped = []
    for index in range(len(plain)):
        a, b = plain[index], half[index]
        assert torch.equal(a["dist_label"], b["dist_label"]) and torch.equal(a["actions"][:, 0], b["actions"][:, 0])
        is_mirrored = not torch.equal(a["obs"], b["obs"])
        flipped.append(is_mirrored)
        if is_mirrored:
            assert torch.equal(b["obs"], torch.flip(a["obs"], dims=[-1]))
            torch.testing.assert_close(b["goal"], a["goal"] * torch.tensor([1.0, -1.0]))
        assert torch.equal(half[index]["obs"], b["obs"])  # the same item again: the same choice
    assert 0.3 < np.mean(flipped) < 0.7


def test_mirrored_frames_get_rows_of_their_own_in_a_frame_table() -> None:
    train = [_arc(0.05, _frames(30, 1), "a"), _arc(-0.02, _frames(30, 2), "b")]
    module = ViNTDataModule(train, [], get_task("position")(), _sampling(), variation=TrainingVariation(mirror=1.0))
    item = module.train_set[0]
    plain = ViNTDataModule(train, [], get_task("position")(), _sampling()).train_set[0]
    assert torch.equal(item["obs_index"], plain["obs_index"] + 60)  # past both trajectories' 60 frames


def _sampling():
    from vint_adapt.data.sampling import SamplingConfig

    return SamplingConfig()


def test_the_frozen_encoder_table_holds_the_flipped_frames_features() -> None:
    from vint_adapt.model.freezing import freeze_obs_encoder
    from vint_adapt.model.vint import ViNT
    from vint_adapt.registry import get_adapter
    from vint_adapt.train import frozen_obs_features

    torch.manual_seed(0)
    model = ViNT(context_size=1, mha_num_attention_layers=1)
    model.set_goal_encoder(get_adapter("gps")(token_dim=512))
    freeze_obs_encoder(model)
    size = (64, 85)  # the encoder's input size
    train, val = [_arc(0.05, _frames(12, 1, size), "a")], [_arc(0.0, _frames(12, 2, size), "v")]
    import tempfile

    with tempfile.TemporaryDirectory() as cache_dir:
        cfg = compose_config("task=gps_frozen_encoder", "data.mirror=0.5", f"paths.cache_dir={cache_dir}")
        table, offsets, mirror_offset = frozen_obs_features(cfg, model, train, val)
    assert offsets == ([0], [12]) and mirror_offset == 24 and table.shape[0] == 36
    flipped = compute_frame_features(model.obs_encoder, np.ascontiguousarray(train[0].frames[:, :, ::-1]))
    torch.testing.assert_close(table[24:], flipped)
    # a mirrored item's rows point at the features of exactly the frames it shows
    module = ViNTDataModule(train, val, get_task("position")(), _sampling(), frame_offsets=offsets,
                            variation=TrainingVariation(mirror=1.0), mirror_offset=mirror_offset)
    item = module.train_set[0]
    shown = item["obs"].reshape(-1, 3, *size).permute(0, 2, 3, 1).numpy()
    torch.testing.assert_close(table[item["obs_index"]], compute_frame_features(model.obs_encoder, shown))


def test_a_goal_that_cannot_be_mirrored_and_a_bad_probability_are_refused_by_name() -> None:
    class Opaque(TaskSpec):
        name = "opaque"

        def draw_goal(self, rng, sample, trajectories, goals_index, config):  # pragma: no cover - never drawn
            raise AssertionError

        def training_goal(self, draw, trajectories, goal_pos):  # pragma: no cover
            raise AssertionError

        def eval_goal(self, ctx):  # pragma: no cover
            raise AssertionError

    traj = _arc(0.0, _frames(20))
    assert not Opaque().can_mirror and all(get_task(name)().can_mirror for name in ("position", "routing", "image"))
    ViNTDataset([traj], Opaque())  # fine without mirroring
    with pytest.raises(ValueError, match="'opaque' goal cannot be mirrored.*data.mirror=0"):
        ViNTDataset([traj], Opaque(), variation=TrainingVariation(mirror=0.5))
    with pytest.raises(ValueError, match="data.mirror must be a number in \\[0, 1\\]"):
        ViNTDataset([traj], get_task("position")(), variation=TrainingVariation(mirror=1.5))
