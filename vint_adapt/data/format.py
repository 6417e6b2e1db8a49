"""The official ViNT dataset layout: atomic writing and validated reading.

Layout of a dataset root::

    <root>/<traj>/0.jpg ... T-1.jpg      frames, oldest first
    <root>/<traj>/traj_data.pkl          {"position": float64 [T, 2], "yaw": float64 [T]} (world frame, see geometry)
    <root>/train/traj_names.txt          one trajectory folder name per line (likewise test/)
    <root>/vint_adapt_meta.json          ours only: fps, metric_waypoint_spacing, town, per-trajectory info

A trajectory is written into a ``.tmp-*`` folder and renamed into place when complete, and split lists and
metadata are replaced atomically, so a killed writer never leaves something a reader would take as whole.
Readers accept users' official-layout datasets without our metadata when ``metric_waypoint_spacing`` is given.
"""

from __future__ import annotations

import json
import os
import pickle
import re
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from vint_adapt.atomic import TMP_PREFIX, write_bytes, write_json
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.safe_pickle import load_data_pickle

META_FILE = "vint_adapt_meta.json"
TRAJ_FILE = "traj_data.pkl"
INFO_FILE = "vint_adapt_info.json"
SPLIT_FILE = "traj_names.txt"
FORMAT_VERSION = 1
DEFAULT_FPS = 4.0
MIN_TRAJECTORY_FRAMES = 8
FRAME_RE = re.compile(r"^(\d+)\.jpg$")


class DatasetError(ValueError):
    """A dataset folder or file is missing, malformed or inconsistent (the message names it)."""


# ---------------------------------------------------------------------------------------------- writing
def write_json_atomic(path: Path, obj: Any) -> None:
    """Atomically write ``obj`` as indented JSON (a dataset's metadata)."""
    write_json(path, obj, indent=1)


def write_split(root: Path, split: str, names: list[str]) -> Path:
    """Atomically write ``<root>/<split>/traj_names.txt``."""
    folder = Path(root) / split
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / SPLIT_FILE
    write_bytes(path, "".join(f"{n}\n" for n in names).encode())
    return path


def traj_data_bytes(position: np.ndarray, yaw: np.ndarray) -> bytes:
    """Pickle of the official ``traj_data.pkl`` dict (float64 arrays only)."""
    position = np.ascontiguousarray(position, dtype=np.float64)
    yaw = np.ascontiguousarray(yaw, dtype=np.float64)
    if position.ndim != 2 or position.shape[1] != 2 or yaw.shape != (position.shape[0],):
        raise ValueError(f"position must be [T, 2] and yaw [T], got {position.shape} and {yaw.shape}")
    return pickle.dumps({"position": position, "yaw": yaw}, protocol=4)


class TrajectoryWriter:
    """Streams one trajectory's frames into a temporary folder; :meth:`commit` renames it into place."""

    def __init__(self, root: Path, name: str, jpeg_quality: int = 95) -> None:
        self.root, self.name = Path(root), name
        self.final = self.root / name
        if self.final.exists():
            raise DatasetError(f"trajectory folder {self.final} already exists")
        self.tmp = self.root / f"{TMP_PREFIX}{name}.{os.getpid()}"
        if self.tmp.exists():
            shutil.rmtree(self.tmp)
        self.tmp.mkdir(parents=True)
        self.quality = jpeg_quality
        self.count = 0

    def add_frame(self, frame: np.ndarray) -> None:
        """Append a ``uint8 [H, W, 3]`` frame as ``<count>.jpg``."""
        Image.fromarray(np.asarray(frame, dtype=np.uint8)).save(self.tmp / f"{self.count}.jpg", quality=self.quality)
        self.count += 1

    def commit(self, position: np.ndarray, yaw: np.ndarray, info: dict | None = None) -> Path:
        """Write poses (and our per-trajectory info) and move the folder into place."""
        if len(position) != self.count:
            raise ValueError(f"{self.name}: {self.count} frames but {len(position)} poses")
        (self.tmp / TRAJ_FILE).write_bytes(traj_data_bytes(position, yaw))
        if info is not None:
            (self.tmp / INFO_FILE).write_text(json.dumps(info))
        os.rename(self.tmp, self.final)
        return self.final

    def abort(self) -> None:
        """Remove the temporary folder."""
        shutil.rmtree(self.tmp, ignore_errors=True)


# ---------------------------------------------------------------------------------------------- reading
def read_meta(root: Path) -> dict | None:
    """Our metadata of a dataset root, or None when it has none (a user's official-layout dataset)."""
    path = Path(root) / META_FILE
    if not path.is_file():
        return None
    try:
        meta = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise DatasetError(f"{path}: unreadable metadata ({err})") from err
    if not isinstance(meta, dict):
        raise DatasetError(f"{path}: metadata must be a JSON object")
    return meta


def read_split(root: Path, split: str) -> list[str]:
    """Trajectory names listed in ``<root>/<split>/traj_names.txt``."""
    path = Path(root) / split / SPLIT_FILE
    if not path.is_file():
        raise DatasetError(f"missing split file {path} (expected one trajectory folder name per line)")
    names = [line.strip() for line in path.read_text().splitlines() if line.strip()]
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise DatasetError(f"{path}: trajectory '{name}' is listed twice")
        if "/" in name or name.startswith("."):
            raise DatasetError(f"{path}: '{name}' is not a trajectory folder name")
        seen.add(name)
    return names


@dataclass
class TrajectoryScan:
    """A validated trajectory folder: poses and its frame files with their sizes and mtimes."""

    name: str
    folder: Path
    position: np.ndarray
    yaw: np.ndarray
    frames: list[tuple[str, int, int]]  # (file name, size, mtime_ns), in frame order


def scan_trajectory(folder: Path, min_length: int = MIN_TRAJECTORY_FRAMES) -> TrajectoryScan:
    """Validate one trajectory folder: poses present and finite, frames 0..T-1 exactly, long enough."""
    folder = Path(folder)
    if not folder.is_dir():
        raise DatasetError(f"trajectory folder {folder} is listed in the split file but does not exist")
    pkl = folder / TRAJ_FILE
    if not pkl.is_file():
        raise DatasetError(f"{folder}: missing {TRAJ_FILE}")
    try:
        data = load_data_pickle(str(pkl))
    except Exception as err:  # noqa: BLE001 - any failure to read user data is reported the same way
        raise DatasetError(f"{pkl}: unreadable ({type(err).__name__}: {err})") from err
    if not isinstance(data, dict) or "position" not in data or "yaw" not in data:
        raise DatasetError(f"{pkl}: expected a dict with 'position' and 'yaw'")
    try:
        position = np.asarray(data["position"], dtype=np.float64)
        yaw = np.asarray(data["yaw"], dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise DatasetError(f"{pkl}: position / yaw are not numeric arrays ({err})") from err
    if yaw.ndim == 2 and yaw.shape[1] == 1:  # some official datasets store yaw as [T, 1]
        yaw = yaw[:, 0]
    if position.ndim != 2 or position.shape[1] < 2 or yaw.ndim != 1 or len(yaw) != len(position):
        raise DatasetError(f"{pkl}: position must be [T, 2] and yaw [T], got {position.shape} and {yaw.shape}")
    position = np.ascontiguousarray(position[:, :2])
    if not (np.isfinite(position).all() and np.isfinite(yaw).all()):
        bad = int(np.flatnonzero(~(np.isfinite(position).all(axis=1) & np.isfinite(yaw)))[0])
        raise DatasetError(f"{pkl}: non-finite pose at frame {bad}")
    frames: dict[int, tuple[str, int, int]] = {}
    with os.scandir(folder) as entries:
        for entry in entries:
            match = FRAME_RE.match(entry.name)
            if match:
                stat = entry.stat()
                frames[int(match.group(1))] = (entry.name, stat.st_size, stat.st_mtime_ns)
    length = len(position)
    missing = [i for i in range(length) if i not in frames]
    if missing:
        raise DatasetError(f"{folder}: {len(missing)} frame(s) missing for {length} poses, first {missing[0]}.jpg")
    extra = sorted(i for i in frames if i >= length)
    if extra:
        raise DatasetError(f"{folder}: {len(extra)} frame(s) beyond the {length} poses, first {extra[0]}.jpg "
                           "(frame count and pose length disagree)")
    if length < min_length:
        raise DatasetError(f"{folder}: only {length} frames, fewer than the minimum of {min_length}")
    return TrajectoryScan(folder.name, folder, position, yaw, [frames[i] for i in range(length)])


def load_dataset(root: str | Path, split: str = "train", metric_waypoint_spacing: float | None = None,
                 image_size: tuple[int, int] = (64, 85), cache_dir: str | Path | None = None,
                 min_length: int = MIN_TRAJECTORY_FRAMES) -> list[Trajectory]:
    """Read and validate one split of an official-layout dataset (ours or a user's).

    Frames come from a packed memory-mapped cache (built, or rebuilt when any source file changed, on first
    use), resized to ``image_size`` (H, W). ``metric_waypoint_spacing`` overrides the metadata's and is
    required for datasets without ``vint_adapt_meta.json``. Raises :class:`DatasetError` naming the culprit.
    """
    from vint_adapt.data.frame_cache import load_frames

    root = Path(root)
    if not root.is_dir():
        raise DatasetError(f"dataset root {root} does not exist or is not a folder")
    meta = read_meta(root)
    if meta is not None and meta.get("status", "complete") != "complete":
        raise DatasetError(f"{root}: the collection is incomplete ({META_FILE} status '{meta.get('status')}'); "
                           "re-run the same collection to resume it")
    spacing = metric_waypoint_spacing
    if spacing is None and meta is not None:
        spacing = meta.get("metric_waypoint_spacing")
    if spacing is None:
        raise DatasetError(f"{root} has no {META_FILE}, so its metric_waypoint_spacing (metres travelled per frame "
                           "at the nominal speed) is unknown: pass metric_waypoint_spacing=...")
    spacing = float(spacing)
    if not (np.isfinite(spacing) and spacing > 0):
        raise DatasetError(f"{root}: metric_waypoint_spacing must be a positive number, got {spacing}")
    fps = float(meta.get("fps", DEFAULT_FPS)) if meta else DEFAULT_FPS
    names = read_split(root, split)
    scans = [scan_trajectory(root / name, min_length) for name in names]
    frames, offsets = load_frames(root, split, scans, image_size, cache_dir)
    infos = (meta or {}).get("trajectories", {})
    # our collections' poses share their town's world frame: the town names it (data/cross_drive.py pairs drives)
    town = {"town": meta["town_name"]} if meta and meta.get("town_name") else {}
    town.update(_topdown_scale(meta, image_size))
    return [Trajectory(name=scan.name, frames=frames[offsets[k]:offsets[k + 1]], position=scan.position,
                       yaw=scan.yaw, metric_waypoint_spacing=spacing, fps=fps,
                       info={**town, **infos.get(scan.name, {})})
            for k, scan in enumerate(scans)]


def _topdown_scale(meta: dict | None, image_size: tuple[int, int]) -> dict:
    """``{"topdown_metres_per_pixel": m}`` of a collection of heading-up top-down frames as loaded at
    ``image_size`` (the collected scale times the resize), or nothing when the frames are not top-down ones of
    a known scale (a forward camera, a user's dataset); ``data.lateral_shift`` needs it."""
    town, collected = (meta or {}).get("town") or {}, (meta or {}).get("image_size")
    if town.get("camera", "topdown") != "topdown" or not town.get("camera_scale") or not collected:
        return {}
    return {"topdown_metres_per_pixel": float(town["camera_scale"]) * float(collected[1]) / float(image_size[1])}
