"""Official ViNT sample index, goal sampling and action mask (visualnav-transformer @ dca7981).

Index facts reproduced from ``ViNT_Dataset._build_index``: a sample exists for every
``curr_time in [context_size * spacing, T - end_slack - len_traj_pred * spacing)``, with
``max_goal_dist = min(max_dist_cat * spacing, T - curr_time - 1)`` frames; the goals index lists every
frame of every trajectory of the split (negatives are drawn from it, so they may come from the same
trajectory, as officially).

Randomness is never global: every draw uses a generator derived from ``(seed, epoch, index)``, so a
sample is the same in any worker, in any order, and after resuming.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Sequence

import numpy as np


@dataclass  # not frozen: the data.* config schema (a Hydra structured config) inherits it
class GoalSampling:
    """How windows, goals and action labels are drawn from a trajectory (names and defaults of the released
    ``vint.yaml``). Declared once: the ``data.*`` config schema inherits these fields.

    ``min_action_distance`` / ``max_action_distance`` are *exclusive* bounds, as in the official mask
    ``min < distance < max``: the defaults 0 and 10 mask in distances 1..9.
    """

    waypoint_spacing: int = 1
    min_dist_cat: int = 0
    max_dist_cat: int = 20
    min_action_distance: int = 0
    max_action_distance: int = 10
    end_slack: int = 0


@dataclass  # not frozen: the data.* config schema inherits it too
class TrainingVariation:
    """How training items are varied (validation items never are, so validation losses stay comparable).
    Declared once: the ``data.*`` config schema inherits these fields; :class:`~vint_adapt.data.dataset.
    ViNTDataset` applies them."""

    # 0..1: the probability an item is mirrored left-right, frames, labels and goal alike (data/augment.py:
    # mirror_item); lane keeping is symmetric, a bias learnt from a few drives is not
    mirror: float = 0.0
    # 0..1: the probability an item's past context frames are all replaced by its current frame (ChauffeurNet's
    # past-motion dropout): a policy that sees its past motion can predict the future by continuing it and never
    # learn to read its lane offset from the current frame (results/README.md, session 18, the offset probe).
    # Evaluation always gives the real history.
    history_dropout: float = 0.0
    # 0..1: the probability an item's car is moved sideways, up to lateral_shift_max_m either way in whole pixels
    # of its heading-up top-down frames, with labels that return it to its path as a critically damped motion of
    # time constant lateral_shift_recovery_s (data/lateral_shift.py): the few target drives sit near the lane
    # centre, so an image-goal policy sees little off-centre driving to learn to read its offset from
    lateral_shift: float = 0.0
    lateral_shift_max_m: float = 1.2
    lateral_shift_recovery_s: float = 0.5  # the return's time constant, for turned items too
    # 0..1: the probability an item's car is turned about its centre, up to heading_shift_max_deg either way
    # (whole 0.5-degree steps), its frames rotated and its labels returning to the path the same way: the
    # shifted policy reads its heading at -3.5 where the autopilot steers at -10 and weaves on val (session 29)
    heading_shift: float = 0.0
    heading_shift_max_deg: float = 5.0
    # 0..1: the probability a positive image goal is taken from another drive of the town that passed the
    # item's place within cross_drive_radius_m (data/cross_drive.py): within one drive context and goal show
    # the same traffic, so the distance head can learn traffic continuity instead of the place, which a map
    # built from another drive needs (issue 19). Those items train the distance head only
    cross_drive: float = 0.0
    cross_drive_radius_m: float = 2.0

    @classmethod
    def from_config(cls, data: Any) -> "TrainingVariation":
        """From a ``data`` config node (its :class:`TrainingVariation` fields)."""
        return cls(**{f.name: float(getattr(data, f.name)) for f in fields(TrainingVariation)})


@dataclass
class SamplingConfig(GoalSampling):
    """:class:`GoalSampling` plus the model's context length and prediction horizon: all the samples index
    and the goal draws need."""

    context_size: int = 5
    len_traj_pred: int = 5

    def __post_init__(self) -> None:
        if self.waypoint_spacing < 1 or self.len_traj_pred < 1 or self.context_size < 0:
            raise ValueError("waypoint_spacing and len_traj_pred must be >= 1, context_size >= 0")
        if self.max_dist_cat < self.min_dist_cat:
            raise ValueError("max_dist_cat must be >= min_dist_cat")

    @classmethod
    def from_config(cls, data: Any, context_size: int, len_traj_pred: int) -> "SamplingConfig":
        """From a ``data`` config node (its :class:`GoalSampling` fields) and the backbone's context and horizon."""
        return cls(context_size=int(context_size), len_traj_pred=int(len_traj_pred),
                   **{f.name: int(getattr(data, f.name)) for f in fields(GoalSampling)})

    @property
    def effective_max_dist_cat(self) -> int:
        """Largest distance category: the last of ``range(min, max + 1, spacing)`` as officially."""
        return list(range(self.min_dist_cat, self.max_dist_cat + 1, self.waypoint_spacing))[-1]


@dataclass(frozen=True)
class Sample:
    """One entry of the samples index: trajectory, current frame, furthest goal offset in frames."""

    traj_index: int
    curr_time: int
    max_goal_dist: int


@dataclass(frozen=True)
class GoalDraw:
    """A drawn goal: where it is, whether it is a negative, and its distance label in waypoint steps;
    ``cross_drive``: taken from another drive that passed the sample's place (``data/cross_drive.py``)."""

    traj_index: int
    goal_time: int
    negative: bool
    distance: int
    cross_drive: bool = False


def build_samples_index(traj_lengths: Sequence[int], config: SamplingConfig,
                        excluded_motion: Sequence[Sequence[tuple[int, int]]] | None = None) -> list[Sample]:
    """Samples index over trajectories of the given lengths (official ``samples_index``).

    ``excluded_motion`` (ours, optional): per trajectory, ``(first, last)`` frame spans whose motion
    ``k -> k + 1`` must not be learnt from (an injected steering perturbation). A sample is dropped when its
    action label covers any such step, i.e. ``curr_time <= last`` and ``curr_time + H * spacing > first``.
    """
    spacing = config.waypoint_spacing
    max_frames = config.effective_max_dist_cat * spacing
    horizon = config.len_traj_pred * spacing
    samples = []
    for traj_index, length in enumerate(traj_lengths):
        begin = config.context_size * spacing
        end = length - config.end_slack - horizon
        spans = excluded_motion[traj_index] if excluded_motion is not None else ()
        for curr_time in range(begin, end):
            if any(curr_time <= last and curr_time + horizon > first for first, last in spans):
                continue
            samples.append(Sample(traj_index, curr_time, min(max_frames, length - curr_time - 1)))
    return samples


def perturbed_motion(info: dict) -> list[tuple[int, int]]:
    """``(first, last)`` motion-step spans of a collected trajectory's steering perturbations (its info).

    A perturbation recorded as frames ``[start_frame, end_frame)`` (the first frame captured after it began,
    the first frame at or after it ended) replaced the steering during the steps ``start_frame - 1`` to
    ``end_frame - 1``. Datasets without our metadata have none.
    """
    return [(max(int(p["start_frame"]) - 1, 0), int(p["end_frame"]) - 1) for p in info.get("perturbations", ())]


def build_goals_index(traj_lengths: Sequence[int]) -> np.ndarray:
    """Goals index ``int64 [N, 2]`` of ``(traj_index, frame)`` for every frame of the split."""
    if not traj_lengths:
        return np.zeros((0, 2), dtype=np.int64)
    return np.concatenate(
        [np.stack([np.full(n, i), np.arange(n)], axis=1) for i, n in enumerate(traj_lengths)]
    ).astype(np.int64)


def sample_rng(seed: int, epoch: int, index: int, stream: int = 0) -> np.random.Generator:
    """Independent generator for sample ``index`` of ``epoch``: reproducible across workers and resumes.
    ``stream`` > 0 gives another independent generator for the same sample (stream 0 is the item's own)."""
    key = [int(seed), int(epoch), int(index)] + ([int(stream)] if stream else [])
    return np.random.default_rng(key)


def window_runs(traj_indices: Sequence[int], size: int) -> list[list[int]]:
    """Sample indices cut into runs of up to ``size`` consecutive windows of one trajectory (``traj_indices``:
    each sample's trajectory, in index order; only a trajectory's last run is shorter)."""
    runs: list[list[int]] = []
    previous = None
    for index, traj_index in enumerate(traj_indices):
        if runs and previous == traj_index and len(runs[-1]) < size:
            runs[-1].append(index)
        else:
            runs.append([index])
        previous = traj_index
    return runs


def draw_negative(rng: np.random.Generator, goals_index: np.ndarray, config: SamplingConfig) -> GoalDraw:
    """A negative goal: a uniformly random frame of the split, labelled with the largest distance."""
    traj_index, goal_time = goals_index[rng.integers(0, len(goals_index))]
    return GoalDraw(int(traj_index), int(goal_time), True, config.effective_max_dist_cat)


def draw_image_goal(
    rng: np.random.Generator, sample: Sample, goals_index: np.ndarray, config: SamplingConfig
) -> GoalDraw:
    """Official image-goal draw: offset uniform over ``0..max_goal_dist``; offset 0 is a negative.

    Offsets count waypoint steps. The official code draws ``0..max_goal_dist`` *frames* and multiplies
    by the spacing, which overruns the trajectory for ``waypoint_spacing > 1``; here the range is
    ``0..max_goal_dist // spacing`` steps, identical for the released spacing of 1.
    """
    steps = rng.integers(0, sample.max_goal_dist // config.waypoint_spacing + 1)
    if steps == 0:
        return draw_negative(rng, goals_index, config)
    goal_time = sample.curr_time + int(steps) * config.waypoint_spacing
    return GoalDraw(sample.traj_index, goal_time, False, int(steps))


def draw_window_goal(
    rng: np.random.Generator, sample: Sample, traj_len: int, min_frames: int, max_frames: int,
    config: SamplingConfig,
) -> GoalDraw:
    """Positive goal ``min_frames..max_frames`` frames ahead (uniform), clipped to the trajectory end.

    The distance label is the offset in waypoint steps (floored).
    """
    if not 1 <= min_frames <= max_frames:
        raise ValueError(f"need 1 <= min_frames <= max_frames, got {min_frames}, {max_frames}")
    room = traj_len - 1 - sample.curr_time
    if room < 1:
        raise ValueError(f"no future frame after {sample.curr_time} in a trajectory of {traj_len}")
    offset = min(int(rng.integers(min_frames, max_frames + 1)), room)
    return GoalDraw(sample.traj_index, sample.curr_time + offset, False, offset // config.waypoint_spacing)


def action_mask(draw: GoalDraw, config: SamplingConfig) -> bool:
    """Official action mask: ``min_action_distance < distance < max_action_distance`` and not negative; never
    for a cross-drive goal (that drive may turn off after the place: the sample's own future does not lead to
    it)."""
    return (
        not draw.negative
        and not draw.cross_drive
        and config.min_action_distance < draw.distance < config.max_action_distance
    )
