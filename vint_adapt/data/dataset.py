"""ViNT training dataset over in-memory trajectories, with the goal modality given by a task spec."""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np
import torch
from torch.utils.data import Dataset

from vint_adapt.data.augment import check_strength, mirror_item
from vint_adapt.data.cross_drive import CrossDriveMatches
from vint_adapt.data.labels import action_labels, goal_in_ego_frame, label_normalizer
from vint_adapt.data.lateral_shift import (
    YAW_STEP_DEG,
    EgoBox,
    draw_shift_pixels,
    draw_yaw_steps,
    max_shift_pixels,
    max_yaw_steps,
    moved_goal,
    recovered_actions,
    rotate_frames,
    shift_frames,
)
from vint_adapt.data.sampling import (
    SamplingConfig,
    TrainingVariation,
    action_mask,
    build_goals_index,
    build_samples_index,
    perturbed_motion,
    sample_rng,
    window_runs,
)
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.data.transforms import frames_to_channels

if TYPE_CHECKING:
    from vint_adapt.tasks.base import TaskSpec


SHIFT_RUN_STREAM = 1  # sample_rng's stream for a run's shift and turn, apart from its first item's own draws


class ViNTDataset(Dataset):
    """Official ViNT samples over ``trajectories``, indexed and drawn as ``sampling`` says (default: the released
    settings); the ``task`` spec draws the goal and builds ``goal``.

    Items are dicts: ``obs`` uint8 ``[3(P+1), H, W]`` (context frames oldest→current, spaced by
    ``waypoint_spacing``), ``goal`` (task-defined), ``dist_label`` float32 scalar, ``actions`` float32
    ``[H, 4]`` (``[H, 2]`` without ``learn_angle``), ``action_mask`` float32 0/1, ``goal_pos`` float32
    ``[2]`` (zeros for negatives: the official value there is a meaningless current-trajectory pose).

    ``variation`` (:class:`~vint_adapt.data.sampling.TrainingVariation`; none by default) varies the items:
    with ``cross_drive`` p > 0 a positive image goal is, with probability p, taken from another drive of the
    town that passed the sample's place (:class:`~vint_adapt.data.cross_drive.CrossDriveMatches`, within
    ``cross_drive_radius_m``): same distance label, no action label; with ``history_dropout`` p the past
    context frames are the current one; with ``lateral_shift`` p the car is moved sideways by up to
    ``lateral_shift_max_m``, with ``heading_shift`` p turned by up to ``heading_shift_max_deg``, and its labels
    steer it back (:mod:`vint_adapt.data.lateral_shift`; top-down frames of known scale only; with
    ``shift_group`` k > 1 each run of k consecutive windows of a trajectory, the runs shared-frame batches are
    made of, takes one draw, so its windows' frames stay the same frames); with ``mirror`` p an item is mirrored
    left-right (:func:`~vint_adapt.data.augment.mirror_item`; its ``obs_index`` then points ``mirror_offset``
    rows further, at the mirrored frames).

    Draws depend only on ``(seed, epoch, index)``. The epoch sits in shared memory, so
    :meth:`set_epoch` reaches DataLoader workers, persistent ones included.
    """

    def __init__(
        self,
        trajectories: Sequence[Trajectory],
        task: "TaskSpec",
        sampling: SamplingConfig | None = None,
        *,
        learn_angle: bool = True,
        normalize: bool = True,
        seed: int = 0,
        frame_offsets: Sequence[int] | None = None,
        skip_perturbed: bool = True,
        variation: TrainingVariation | None = None,
        mirror_offset: int | None = None,
        shift_group: int = 1,
    ) -> None:
        self.trajectories = list(trajectories)
        # with offsets (each trajectory's first row in a per-frame table), items also carry ``obs_index``: the
        # rows of their context frames (for cached encoder features, or to encode shared frames once), and
        # ``traj_index``
        self.frame_offsets = None if frame_offsets is None else np.asarray(frame_offsets, dtype=np.int64)
        self.task = task
        # data.mirror: items mirrored left-right with this probability (data/augment.py: mirror_item); their
        # frames' rows in the per-frame table are ``mirror_offset`` further on
        variation = variation or TrainingVariation()
        self.mirror = check_strength(variation.mirror, "data.mirror")
        if self.mirror and not task.can_mirror:
            from vint_adapt.tasks.base import cannot_mirror_message

            raise ValueError(cannot_mirror_message(task))
        if self.mirror and frame_offsets is not None and mirror_offset is None:
            raise ValueError("data.mirror with a per-frame table needs mirror_offset, the mirrored frames' first row")
        self.mirror_offset = mirror_offset
        # data.history_dropout: items whose past context frames are all their current frame, with this probability
        self.history_dropout = check_strength(variation.history_dropout, "data.history_dropout")
        # data.lateral_shift / data.heading_shift: items moved sideways / turned with these probabilities, each
        # drawn on its own (data/lateral_shift.py)
        self.lateral_shift = check_strength(variation.lateral_shift, "data.lateral_shift")
        self.lateral_shift_max_m = float(variation.lateral_shift_max_m)
        self.lateral_shift_recovery_s = float(variation.lateral_shift_recovery_s)
        self.heading_shift = check_strength(variation.heading_shift, "data.heading_shift")
        self.heading_shift_max_deg = float(variation.heading_shift_max_deg)
        self.moves_view = bool(self.lateral_shift or self.heading_shift)
        if self.moves_view:
            self._check_viewpoint()
        # data.cross_drive: positive image goals from another drive of the town, with this probability
        self.cross_drive = check_strength(variation.cross_drive, "data.cross_drive")
        self.cross_drive_matches = None
        if self.cross_drive:
            if not task.cross_drive_goals:
                raise ValueError(f"data.cross_drive: the '{task.name}' goal has no meaning on another drive "
                                 "(only image goals do); set data.cross_drive=0")
            self.cross_drive_matches = CrossDriveMatches(self.trajectories, variation.cross_drive_radius_m)
            if self.cross_drive_matches.coverage() == 0.0:
                raise ValueError("data.cross_drive: no two drives of a town pass the same place (or the trajectories "
                                 "carry no info['town'], as a dataset outside the simulator's collections does); "
                                 "set data.cross_drive=0")
        self.config = sampling if sampling is not None else SamplingConfig()
        self.learn_angle = learn_angle
        self.normalize = normalize
        self.seed = int(seed)
        lengths = [len(t) for t in self.trajectories]
        # labels are the executed future: where it includes an injected steering perturbation it shows bad
        # driving, so those samples are left out (the frames stay in context windows and as goals)
        excluded = [perturbed_motion(t.info) for t in self.trajectories] if skip_perturbed else None
        self.samples = build_samples_index(lengths, self.config, excluded)
        self.goals_index = build_goals_index(lengths)
        # shifts and turns with shared frames: each sample's run (its first index) draws the run's one move
        self._shift_run_start = None
        if self.moves_view and int(shift_group) > 1:
            self._shift_run_start = np.empty(len(self.samples), dtype=np.int64)
            for run in window_runs([sample.traj_index for sample in self.samples], int(shift_group)):
                self._shift_run_start[run] = run[0]
        self._epoch = torch.zeros((), dtype=torch.int64).share_memory_()

    def _check_viewpoint(self) -> None:
        option = "data.lateral_shift" if self.lateral_shift else "data.heading_shift"
        if self.lateral_shift_recovery_s <= 0 or (self.lateral_shift and self.lateral_shift_max_m <= 0):
            raise ValueError("data.lateral_shift_max_m and data.lateral_shift_recovery_s must be > 0, got "
                             f"{self.lateral_shift_max_m} and {self.lateral_shift_recovery_s}")
        unknown = [t.name for t in self.trajectories if not t.info.get("topdown_metres_per_pixel")]
        if unknown:
            raise ValueError(f"{option} moves the car in heading-up top-down frames, but {len(unknown)} "
                             f"trajectories (e.g. {unknown[0]}) are not top-down frames of known scale (the "
                             "simulator's top-down collections record it; forward cameras and users' datasets "
                             f"cannot be moved): set {option}=0")
        if self.heading_shift:
            max_yaw_steps(self.heading_shift_max_deg)  # raises below one step
        if self.lateral_shift:
            for trajectory in self.trajectories:  # raises when the largest shift is under a pixel
                max_shift_pixels(self.lateral_shift_max_m, float(trajectory.info["topdown_metres_per_pixel"]))

    @property
    def epoch(self) -> int:
        """The epoch the per-sample generators are derived from."""
        return int(self._epoch.item())

    def set_epoch(self, epoch: int) -> None:
        """Select the epoch for goal draws (call before each epoch, e.g. from a Lightning hook)."""
        self._epoch.fill_(int(epoch))

    def __len__(self) -> int:
        return len(self.samples)

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        return self.item(index, self.epoch)

    def item(self, index: int, epoch: int) -> dict[str, torch.Tensor]:
        """Sample ``index`` with the goal draw of ``epoch`` (``dataset[index]`` uses the current epoch)."""
        sample = self.samples[index]
        cfg = self.config
        traj = self.trajectories[sample.traj_index]
        rng = sample_rng(self.seed, epoch, index)
        draw = self.task.draw_goal(rng, sample, self.trajectories, self.goals_index, cfg)
        if self.cross_drive_matches is not None and not draw.negative and rng.random() < self.cross_drive:
            draw = self.cross_drive_matches.goal(rng, sample, draw) or draw

        spacing = cfg.waypoint_spacing
        context_times = np.arange(
            sample.curr_time - cfg.context_size * spacing, sample.curr_time + 1, spacing
        )
        if self.history_dropout and rng.random() < self.history_dropout:  # drawn after the goal, as mirroring
            context_times = np.full_like(context_times, sample.curr_time)
        obs = frames_to_channels(traj.frames[context_times])
        shift, turn = self._draw_move(rng, epoch, index, traj)

        actions, goal_pos = action_labels(
            traj.position,
            traj.yaw,
            sample.curr_time,
            draw.goal_time,
            cfg.len_traj_pred,
            spacing,
            traj.metric_waypoint_spacing,
            learn_angle=self.learn_angle,
            normalize=self.normalize,
        )
        if draw.negative:
            goal_pos = np.zeros(2)
        elif draw.cross_drive:  # the other drive's goal pose, in this sample's ego frame
            other = self.trajectories[draw.traj_index]
            goal_pos = goal_in_ego_frame(traj.position[sample.curr_time], traj.yaw[sample.curr_time],
                                         other.position[draw.goal_time],
                                         label_normalizer(traj.metric_waypoint_spacing, spacing, self.normalize))
        if shift or turn:
            obs, actions, goal_pos = self._moved(traj, obs, actions, goal_pos, shift, turn)
        goal = self.task.training_goal(draw, self.trajectories, goal_pos)

        item = {
            "obs": obs,
            "goal": goal,
            "dist_label": torch.tensor(float(draw.distance), dtype=torch.float32),
            "negative": torch.tensor(bool(draw.negative)),  # a goal from anywhere in the split (distance: "far")
            "actions": torch.as_tensor(actions, dtype=torch.float32),
            "action_mask": torch.tensor(float(action_mask(draw, cfg)), dtype=torch.float32),
            "goal_pos": torch.as_tensor(goal_pos, dtype=torch.float32),
        }
        if self.frame_offsets is not None:
            item["obs_index"] = torch.from_numpy(self.frame_offsets[sample.traj_index] + context_times)
            item["traj_index"] = torch.tensor(sample.traj_index, dtype=torch.int64)
            if self.moves_view:  # a moved frame is not its row's frame: shared frames are keyed by both
                item["view_shift"] = torch.tensor([shift, turn], dtype=torch.int64)
        if self.mirror and rng.random() < self.mirror:  # drawn after the goal: the goal draws stay as without
            item = mirror_item(item, self.task, self.mirror_offset)
        return item

    def _draw_move(self, rng: np.random.Generator, epoch: int, index: int, traj: Trajectory) -> tuple[int, int]:
        """The whole pixels the item's car is moved to its left and the whole ``YAW_STEP_DEG`` steps it is turned
        to its left (0, 0: not moved): drawn from the item's own generator, or, with a ``shift_group``, from its
        run's, so every window of the run moves alike."""
        if not self.moves_view:
            return 0, 0
        if self._shift_run_start is not None:
            rng = sample_rng(self.seed, epoch, int(self._shift_run_start[index]), stream=SHIFT_RUN_STREAM)
        shift = turn = 0
        if self.lateral_shift and rng.random() < self.lateral_shift:
            shift = draw_shift_pixels(rng, self.lateral_shift_max_m, float(traj.info["topdown_metres_per_pixel"]))
        if self.heading_shift and rng.random() < self.heading_shift:
            turn = draw_yaw_steps(rng, self.heading_shift_max_deg)
        return shift, turn

    def _moved(self, traj: Trajectory, obs: torch.Tensor, actions: np.ndarray, goal_pos: np.ndarray,
               pixels: int, turn_steps: int) -> tuple[torch.Tensor, np.ndarray, np.ndarray]:
        """An item's frames and labels with the car ``pixels`` columns to its left and turned ``turn_steps``
        steps to its left (data/lateral_shift.py)."""
        scale = float(traj.info["topdown_metres_per_pixel"])
        cfg = self.config
        normalizer = label_normalizer(traj.metric_waypoint_spacing, cfg.waypoint_spacing, self.normalize)
        offset = pixels * scale / normalizer  # label units
        yaw = float(np.deg2rad(turn_steps * YAW_STEP_DEG))
        times = np.arange(1, cfg.len_traj_pred + 1) * cfg.waypoint_spacing / traj.fps
        ego = EgoBox.of_frame(obs.shape[1], obs.shape[2], scale)
        frames = shift_frames(obs, pixels, ego) if pixels else obs  # moved sideways, then turned in place
        frames = rotate_frames(frames, yaw, ego) if turn_steps else frames
        actions = recovered_actions(actions, offset, times, self.lateral_shift_recovery_s, yaw)
        return frames, actions, moved_goal(goal_pos, offset, yaw)
