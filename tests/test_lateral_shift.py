"""data.lateral_shift: a top-down item seen from beside the car's path, with labels that steer back to it."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import numpy as np
import pytest
import torch

from tests.conftest import compose_config
from vint_adapt.config import validate
from vint_adapt.data import ViNTDataset
from vint_adapt.data.lateral_shift import (EgoBox, moved_goal, recovered_actions, recovery_fraction,
                                           recovery_from_drift, rotate_frames, shift_frames)
from vint_adapt.data.sampling import TrainingVariation, window_runs
from vint_adapt.data.transforms import distinct_frames, frame_keys, normalize_frames
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.geometry import wrap_angle
from vint_adapt import ViNT
from vint_adapt.registry import get_task
from vint_adapt.sim.camera import TopDownCamera
from vint_adapt.sim.env import EgoVehicle
from vint_adapt.sim.towns import get_town, load_town_config
from vint_adapt.training.datamodule import collate, trajectory_offsets
from vint_adapt.training.module import ViNTModule


@pytest.fixture(scope="module")
def straight():
    """The target town's camera and a pose on a long straight lane (its left normal too)."""
    town = get_town(load_town_config("target"))
    lane = next(town.lane(i) for i in town.road_lanes if type(town.lane(i)).__name__ == "StraightLane"
                and town.lane(i).length > 50)
    position, heading = lane.position(20.0, 0.0), lane.heading_at(20.0)
    return TopDownCamera(town), np.asarray(position), float(heading), lane


def _ego(position: np.ndarray, heading: float) -> list:
    return [(position, heading, EgoVehicle.LENGTH, EgoVehicle.WIDTH, "ego")]


def test_a_shifted_frame_is_the_frame_rendered_beside_the_car(straight) -> None:
    camera, position, heading, lane = straight
    scale = camera.scale
    box = EgoBox.of_frame(camera.height, camera.width, scale)
    centred = torch.from_numpy(camera.render(position, heading, _ego(position, heading))).permute(2, 0, 1)
    for pixels in (-3, -1, 2, 3):
        # a car `pixels * scale` metres to its left: in highway-env's y-down frame, left of heading h is (sin h, -cos h)
        beside = position + pixels * scale * np.array([np.sin(heading), -np.cos(heading)])
        truth = torch.from_numpy(camera.render(beside, heading, _ego(beside, heading))).permute(2, 0, 1)
        shifted = shift_frames(centred, pixels, box)
        # the columns that entered from outside the frame are guesses; the rest is the camera's own frame
        inside = slice(pixels, None) if pixels > 0 else slice(None, pixels)
        diff = (shifted.int() - truth.int()).abs()[..., inside]
        assert diff.float().mean() < 2.0, pixels
        # the ego where it is drawn (its box's edge pixels are part road: the road beside it has moved)
        interior = (slice(None), slice(box.top + 1, box.bottom), slice(box.left + 1, box.right))
        assert torch.equal(shifted[interior], truth[interior])
        moved = (shifted.int() - centred.int()).abs().float().mean()
        assert moved > 3 * diff.float().mean()  # the shift is not a no-op the bound above would also pass


def test_a_turned_frame_is_the_frame_rendered_from_the_turned_car(straight) -> None:
    camera, position, heading, lane = straight
    box = EgoBox.of_frame(camera.height, camera.width, camera.scale)
    centred = torch.from_numpy(camera.render(position, heading, _ego(position, heading))).permute(2, 0, 1)
    # away from the corners, whose ground the unturned frame never saw
    interior = (slice(None), slice(4, camera.height - 4), slice(8, camera.width - 8))
    rough = lambda frame: (frame[..., 1:].int() - frame[..., :-1].int()).abs()[interior].float().mean()
    for degrees in (-5.0, -1.5, 2.0, 4.5):
        yaw = np.deg2rad(degrees)  # to the car's left: highway-env's heading (y down) decreases
        truth = torch.from_numpy(camera.render(position, heading - yaw, _ego(position, heading - yaw))).permute(2, 0, 1)

        def error(applied: float) -> float:
            return float((rotate_frames(centred, np.deg2rad(applied), box).int() - truth.int()).abs()[interior]
                         .float().mean())

        # the ground texture cannot be redrawn (its residual is ~5.5 grey levels), the geometry is the camera's:
        # the applied turn fits best, better than none or a degree either way
        assert error(degrees) < min(error(degrees - 1.0), error(degrees + 1.0), error(0.0)), degrees
        assert error(degrees) < 6.5, degrees
        turned = rotate_frames(centred, yaw, box)
        assert abs(rough(turned) - rough(centred)) < 0.05 * rough(centred)  # no smoothing cue
    # moved sideways, then turned: the frame of the car beside its path, pointing off it
    beside = position + 2 * camera.scale * np.array([np.sin(heading), -np.cos(heading)])
    yaw = np.deg2rad(3.0)
    truth = torch.from_numpy(camera.render(beside, heading - yaw, _ego(beside, heading - yaw))).permute(2, 0, 1)
    moved = rotate_frames(shift_frames(centred, 2, box), yaw, box)
    unmoved = (centred.int() - truth.int()).abs()[interior].float().mean()
    assert (moved.int() - truth.int()).abs()[interior].float().mean() < 0.5 * unmoved


def test_shift_frames_checks_its_input() -> None:
    box = EgoBox.of_frame(64, 85, 0.4)
    with pytest.raises(ValueError, match="uint8"):
        shift_frames(torch.zeros(3, 64, 85), 1, box)
    with pytest.raises(ValueError, match="leaves nothing"):
        shift_frames(torch.zeros(3, 64, 85, dtype=torch.uint8), 85, box)


def test_recovered_labels_return_to_the_path_like_the_autopilot() -> None:
    times = np.arange(1, 6) * 0.25
    r, dr = recovery_fraction(times, 0.5)
    assert r[-1] == pytest.approx(0.28, abs=0.02)  # the autopilot's -0.72 m/m at the fifth waypoint
    assert np.all(np.diff(r) < 0) and np.all(dr < 0)
    straight = np.stack([np.arange(1, 6.0), np.zeros(5), np.ones(5), np.zeros(5)], axis=1)
    out = recovered_actions(straight, 0.5, times, 0.5)
    np.testing.assert_allclose(out[:, 0], straight[:, 0])
    np.testing.assert_allclose(out[:, 1], -0.5 * (1 - r))  # from 0.5 left of the path back towards it
    assert np.all(np.arctan2(out[:, 3], out[:, 2]) < 0)  # heading turned right, towards the path
    # on a bend the offset lies along the path's normal: waypoints heading 90 degrees left get it along -x
    bend = np.array([[1.0, 0.0, 1.0, 0.0], [1.5, 1.0, 0.0, 1.0]])
    out = recovered_actions(bend, 0.2, times[:2], 0.5)
    np.testing.assert_allclose(out[1, :2], [1.5 - 0.2 * r[1], 1.0 - 0.2])
    assert wrap_angle(np.arctan2(out[1, 3], out[1, 2]) - np.pi / 2) < 0  # turned towards the path: right
    # without heading labels the path's own direction gives the normal
    np.testing.assert_allclose(recovered_actions(straight[:, :2], 0.5, times, 0.5), out_xy := recovered_actions(
        straight, 0.5, times, 0.5)[:, :2])
    assert out_xy.shape == (5, 2)


def test_turned_labels_leave_along_the_car_and_return_to_the_path() -> None:
    times = np.arange(1, 6) * 0.25
    straight = np.stack([np.arange(1, 6.0), np.zeros(5), np.ones(5), np.zeros(5)], axis=1)  # 4 label units / s
    yaw = np.deg2rad(5.0)
    out = recovered_actions(straight, 0.0, times, 0.5, yaw)
    # back in the path's axes the car drifts left from its heading, at most near t = tau, then returns
    c, s = np.cos(yaw), np.sin(yaw)
    path_x, path_y = c * out[:, 0] - s * out[:, 1], s * out[:, 0] + c * out[:, 1]
    q, _ = recovery_from_drift(times, 0.5)
    np.testing.assert_allclose(path_x, straight[:, 0])
    np.testing.assert_allclose(path_y, 4.0 * np.sin(yaw) * q)
    assert np.argmax(path_y) == 1 and path_y[-1] < 0.6 * path_y.max()  # q peaks at t = tau, 0.56 of it by 1.25 s
    # in the turned car's frame the first step goes nearly straight ahead; the car then turns right past the
    # path's direction (-yaw) after t = tau, closing on the path
    assert abs(np.arctan2(out[0, 1], out[0, 0])) < 0.5 * yaw
    headings = np.arctan2(out[:, 3], out[:, 2])
    assert -yaw < headings[0] < -0.5 * yaw and np.all((headings[2:] < -yaw) & (headings[2:] > -1.3 * yaw))
    # no turn: the shift's own labels
    np.testing.assert_allclose(recovered_actions(straight, 0.5, times, 0.5, 0.0), recovered_actions(straight, 0.5,
                                                                                                 times, 0.5))
    # a position goal as the moved car sees it
    goal = moved_goal(np.array([10.0, 0.0]), 0.5, yaw)
    np.testing.assert_allclose([c * goal[0] - s * goal[1], s * goal[0] + c * goal[1]], [10.0, -0.5])


def _drive(metres_per_pixel: float | None = 0.4) -> Trajectory:
    frames = np.random.default_rng(0).integers(0, 256, size=(40, 64, 85, 3), dtype=np.uint8)
    position = np.stack([2.0 * np.arange(40), np.zeros(40)], axis=1)
    info = {} if metres_per_pixel is None else {"topdown_metres_per_pixel": metres_per_pixel}
    return Trajectory("drive", frames, position, np.zeros(40), metric_waypoint_spacing=2.0, fps=4.0, info=info)


def _dataset(task: str, p: float, drive: Trajectory | None = None, **options) -> ViNTDataset:
    return ViNTDataset([drive or _drive()], get_task(task)(), seed=3,
                       variation=TrainingVariation(lateral_shift=p, **options))


def test_shifted_items_move_frames_labels_and_a_position_goal_together() -> None:
    plain, shifted = _dataset("position", 0.0), _dataset("position", 1.0)
    offsets = []
    for index in range(len(plain)):
        a, b = plain[index], shifted[index]
        assert torch.equal(a["dist_label"], b["dist_label"]) and torch.equal(a["action_mask"], b["action_mask"])
        offset = float(a["goal_pos"][1] - b["goal_pos"][1])  # label units: metres / 2 m a frame
        pixels = round(offset * 2.0 / 0.4)
        assert pixels != 0 and abs(pixels) <= 3 and offset * 2.0 == pytest.approx(pixels * 0.4, abs=1e-5)
        index_of = torch.clamp(torch.arange(85) - pixels, 0, 84)
        outside = np.r_[0:37, 48:85]  # columns clear of the ego box and of its moved copy
        assert torch.equal(b["obs"][..., outside], a["obs"][..., index_of][..., outside])
        assert b["actions"][-1, 1] < a["actions"][-1, 1] if offset > 0 else b["actions"][-1, 1] > a["actions"][-1, 1]
        offsets.append(pixels)
    assert {-3, -2, -1, 1, 2, 3} <= set(offsets)
    image = _dataset("image", 1.0)[0]  # an image goal is the frame it was: the place to reach
    assert torch.equal(image["goal"], _dataset("image", 0.0)[0]["goal"])


def test_shared_frame_runs_move_alike_and_their_frames_are_told_apart_by_shift() -> None:
    drives = [_drive(), _drive()]
    options = dict(variation=TrainingVariation(lateral_shift=0.5), frame_offsets=trajectory_offsets(drives),
                   shift_group=4)
    first, second = (ViNTDataset(drives, get_task("image")(), seed=seed, **options) for seed in (3, 4))
    runs = window_runs([sample.traj_index for sample in first.samples], 4)
    shifts = [[int(first[i]["view_shift"][0]) for i in run] for run in runs]
    assert all(len(set(run)) == 1 for run in shifts)  # one draw per run of shared frames
    assert {run[0] for run in shifts} > {0} and 0 in {run[0] for run in shifts}  # both moved and kept runs
    # one run with two different shifts in one batch (two seeds): the rows alone would merge their frames
    run = next(r for r in runs if int(first[r[0]]["view_shift"][0]) != int(second[r[0]]["view_shift"][0]))
    batch = collate([first[i] for i in run] + [second[i] for i in run])
    frames, index = distinct_frames(batch["obs"], frame_keys(batch))
    assert torch.equal(frames[index].reshape(batch["obs"].shape), batch["obs"])
    assert frames.shape[0] == 2 * len(torch.unique(batch["obs_index"]))  # still shared within each shift
    # the training module's shared-frame path hands the model each item's own frames
    model = ViNT(context_size=5, len_traj_pred=5, mha_num_attention_layers=1).eval()
    seen = {}
    encode = model.forward_shared_frames

    def spy(frames, context_index, goal):
        seen.update(frames=frames, context_index=context_index)
        return encode(frames, context_index, goal)

    model.forward_shared_frames = spy
    with torch.no_grad():
        ViNTModule(model, share_frames=True).predict_batch(batch)
    rebuilt = seen["frames"][seen["context_index"]].reshape(batch["obs"].shape)
    torch.testing.assert_close(rebuilt, normalize_frames(batch["obs"]))


def test_turned_items_rotate_their_frames_and_labels_in_whole_steps() -> None:
    plain, turned = _dataset("position", 0.0), _dataset("position", 0.0, heading_shift=1.0)
    ego = EgoBox.of_frame(64, 85, 0.4)
    steps = set()
    for index in range(len(plain)):
        a, b = plain[index], turned[index]
        goal = a["goal_pos"].double().numpy()
        angle = np.arctan2(goal[1], goal[0]) - np.arctan2(float(b["goal_pos"][1]), float(b["goal_pos"][0]))
        step = round(np.rad2deg(angle) / 0.5)
        assert step != 0 and abs(step) <= 10 and np.rad2deg(angle) == pytest.approx(step * 0.5, abs=1e-3)
        assert torch.equal(b["obs"], rotate_frames(a["obs"], np.deg2rad(step * 0.5), ego))
        assert torch.equal(a["dist_label"], b["dist_label"])
        steps.add(step)
    assert len(steps) > 5 and min(steps) < 0 < max(steps)


def test_what_cannot_be_shifted_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match="not top-down frames of known scale"):
        _dataset("image", 0.5, _drive(None))
    with pytest.raises(ValueError, match="less than one pixel"):
        _dataset("image", 0.5, lateral_shift_max_m=0.3)
    with pytest.raises(ValueError, match=r"data.lateral_shift must be in \[0, 1\], got 2"):
        validate(compose_config("task=image_finetune", "data.lateral_shift=2"))
    with pytest.raises(ValueError, match="less than one turn step"):
        _dataset("image", 0.0, heading_shift=0.5, heading_shift_max_deg=0.3)
    with pytest.raises(ValueError, match="data.heading_shift moves the car"):
        _dataset("image", 0.0, _drive(None), heading_shift=0.5)
    with pytest.raises(ValueError, match=r"data.heading_shift must be in \[0, 1\], got 2"):
        validate(compose_config("task=image_finetune", "data.heading_shift=2"))
    with pytest.raises(ValueError, match="data.lateral_shift_max_m must be > 0"):
        validate(compose_config("task=image_finetune", "data.lateral_shift_max_m=0"))
