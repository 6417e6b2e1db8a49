"""Cross-drive image goals: the place ahead as another drive of the town saw it (``data.cross_drive``, issue 19).

Within one drive the goal frame shows the same traffic as the context, so a distance head can learn temporal
distance from traffic continuity rather than from the place; a map built from one drive and queried from
another (navigation) then gets no place information from it (results/README.md, session 21's replay). A
cross-drive positive keeps the label's meaning, "k frames from here", but takes the goal from another drive
of the same town that passed the current place: its frame nearest the current pose (within ``radius_m``,
heading within ``max_turn`` rad) plus the same k frames. That drive may take another road after the place,
so such a sample trains the distance head only (:func:`~vint_adapt.data.sampling.action_mask` is off).

It needs the poses of a town's drives in one world frame, which the simulator's collections have (their
trajectories carry ``info['town']``, read from the collection's metadata); a user's dataset without it has no
cross-drive pairs, and a run that asks for them is told so.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Sequence

import numpy as np

from vint_adapt.data.sampling import GoalDraw, Sample
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.geometry import wrap_angle

NONE = -1  # no frame of that drive passed here


class CrossDriveMatches:
    """For every frame of every trajectory, the nearest frame of each other drive of its town that passed the
    same place heading the same way (module docstring)."""

    def __init__(self, trajectories: Sequence[Trajectory], radius_m: float = 2.0, max_turn: float = 0.5) -> None:
        if not radius_m > 0 or not 0 < max_turn <= np.pi:
            raise ValueError(f"data.cross_drive_radius_m must be > 0 (got {radius_m}) and the turn in (0, pi]")
        self.radius_m, self.max_turn = float(radius_m), float(max_turn)
        towns: dict[str, list[int]] = defaultdict(list)
        for index, trajectory in enumerate(trajectories):
            if trajectory.info.get("town") is not None:
                towns[str(trajectory.info["town"])].append(index)
        # per trajectory: the other drives of its town, their lengths and, per frame, each one's matching frame
        # (NONE if none)
        self.others: list[np.ndarray] = [np.zeros(0, dtype=np.int64) for _ in trajectories]
        self.other_lengths: list[np.ndarray] = [np.zeros(0, dtype=np.int64) for _ in trajectories]
        self.frames: list[np.ndarray] = [np.zeros((len(t), 0), dtype=np.int64) for t in trajectories]
        for members in towns.values():
            for i in members:
                others = np.array([j for j in members if j != i], dtype=np.int64)
                self.others[i] = others
                self.other_lengths[i] = np.array([len(trajectories[j]) for j in others], dtype=np.int64)
                self.frames[i] = (np.stack([self._match(trajectories[i], trajectories[j]) for j in others], axis=1)
                                  if len(others) else np.zeros((len(trajectories[i]), 0), dtype=np.int64))

    def _match(self, here: Trajectory, there: Trajectory) -> np.ndarray:
        """Per frame of ``here``: the frame of ``there`` nearest its pose within the radius and turn, else NONE."""
        gap = np.linalg.norm(here.position[:, None, :] - there.position[None, :, :], axis=-1)
        turn = np.abs(wrap_angle(there.yaw[None, :] - here.yaw[:, None]))
        gap = np.where(turn <= self.max_turn, gap, np.inf)
        nearest = gap.argmin(axis=1)
        return np.where(gap[np.arange(len(here)), nearest] <= self.radius_m, nearest, NONE)

    def coverage(self) -> float:
        """The share of all frames that some other drive passed (0 when none did)."""
        total = sum(f.shape[0] for f in self.frames)
        matched = sum(int((f != NONE).any(axis=1).sum()) for f in self.frames)
        return matched / total if total else 0.0

    def goal(self, rng: np.random.Generator, sample: Sample, draw: GoalDraw) -> GoalDraw | None:
        """The same-drive positive ``draw`` of ``sample`` moved to another drive that passed the sample's place
        and went on at least as far; None when no drive did (the caller keeps ``draw``)."""
        offset = draw.goal_time - sample.curr_time
        matched = self.frames[sample.traj_index][sample.curr_time]
        usable = np.flatnonzero((matched != NONE) & (matched + offset < self.other_lengths[sample.traj_index]))
        if not len(usable):
            return None
        pick = usable[rng.integers(0, len(usable))]
        return GoalDraw(int(self.others[sample.traj_index][pick]), int(matched[pick] + offset), False,
                        draw.distance, cross_drive=True)
