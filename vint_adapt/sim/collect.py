"""Collect an autopilot driving dataset in a town, in the official ViNT layout (see :mod:`vint_adapt.data.format`).

The requested hours become ``hours * 3600 * fps`` frames, cut into trajectories of a fixed planned length;
trajectory ``i`` depends only on ``(seed, i)``, so the dataset is identical however the trajectories are spread
over worker processes, and an interrupted collection resumes by skipping the trajectory folders that exist.
Within a trajectory the ego chains random routes (shortest paths between random lanes) and now and then gets
a lane-recovery perturbation. A trajectory ends early on a collision or when stuck in traffic; extra
trajectories then top the dataset up to the requested frame count.
"""

from __future__ import annotations

import hashlib
import json
import os
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_all_start_methods, get_context
from pathlib import Path
from typing import Any

import numpy as np

from vint_adapt.atomic import exclusive_writer, remove_temporaries
from vint_adapt.model.config import IMAGE_SIZE
from vint_adapt.data.format import (FORMAT_VERSION, INFO_FILE, META_FILE, MIN_TRAJECTORY_FRAMES, DatasetError,
                                    TrajectoryWriter, read_meta, write_json_atomic, write_split)
from vint_adapt.runtime import die_with_parent
from vint_adapt.sim.towns import TownConfig, resolve_town_config

COLLECTOR_VERSION = 3  # 3: stronger, more frequent lane-recovery perturbations
FPS = 4
SIM_HZ = 20
STUCK_SECONDS = 8.0
MAX_ROUNDS = 8  # top-up rounds for trajectories that ended early
_ENV_CACHE: dict[str, Any] = {}  # per worker process: one env per (town, image size)


def plan_lengths(total_frames: int, trajectory_frames: int) -> list[int]:
    """Planned frame counts of the trajectories: full chunks, the remainder merged if it would be too short."""
    if total_frames < MIN_TRAJECTORY_FRAMES:
        raise ValueError(f"{total_frames} frames requested; need at least {MIN_TRAJECTORY_FRAMES}")
    trajectory_frames = max(trajectory_frames, MIN_TRAJECTORY_FRAMES)
    lengths = [trajectory_frames] * (total_frames // trajectory_frames)
    rest = total_frames - sum(lengths)
    if rest >= MIN_TRAJECTORY_FRAMES or not lengths:
        lengths.append(rest)
    elif rest:
        lengths[-1] += rest
    return lengths


def split_names(names: list[str], seed: int, test_fraction: float) -> tuple[list[str], list[str]]:
    """Deterministic train / test split of the planned trajectory names."""
    n = len(names)
    n_test = int(round(test_fraction * n))
    if test_fraction > 0 and n >= 2:
        n_test = min(max(n_test, 1), n - 1)
    order = np.random.default_rng(np.random.SeedSequence([seed, 0x5917])).permutation(n)
    test = set(int(i) for i in order[:n_test])
    return [x for i, x in enumerate(names) if i not in test], [x for i, x in enumerate(names) if i in test]


def _fingerprint(collection: dict) -> str:
    return hashlib.sha256(json.dumps(collection, sort_keys=True).encode()).hexdigest()


def _env(config: TownConfig, image_size: tuple[int, int]) -> Any:
    from vint_adapt.sim.env import TownEnv

    key = json.dumps([config.to_dict(), list(image_size)], sort_keys=True)
    if key not in _ENV_CACHE:
        _ENV_CACHE[key] = TownEnv(config, image_size=image_size, sim_hz=SIM_HZ, policy_hz=FPS, traffic=True,
                                  max_steps=None, auto_extend_route=True, terminate_off_road=False)
    return _ENV_CACHE[key]


def collect_trajectory(config: TownConfig, seed: int, index: int, length: int, root: Path, name: str,
                       image_size: tuple[int, int] = IMAGE_SIZE) -> dict:
    """Drive trajectory ``index`` of a collection and write it atomically to ``root/name``; returns its info.

    Nothing is written when the drive ends (collision, stuck) before ``MIN_TRAJECTORY_FRAMES`` frames.
    """
    from vint_adapt.sim.autopilot import LaneRecovery, RouteAutopilot

    env = _env(config, image_size)
    sequence = np.random.SeedSequence([seed, index])
    env_seed = int(sequence.generate_state(1)[0])
    obs, info = env.reset(seed=env_seed)
    controller = LaneRecovery(RouteAutopilot(), np.random.default_rng(sequence.spawn(1)[0]))
    writer = TrajectoryWriter(root, name)
    positions, yaws, progress = [], [], []
    end_reason, slow_since = "length", None
    try:
        for k in range(length):
            writer.add_frame(obs)
            positions.append(info["position"])
            yaws.append(info["yaw"])
            progress.append(info["progress"])
            if k == length - 1:
                break
            obs, _, _, _, info = env.drive(controller)
            if info["collision"]:
                end_reason = "collision"  # the frame of the crash is not kept
                break
            slow_since = (slow_since if slow_since is not None else info["time"]) if info["speed"] < 0.3 else None
            if slow_since is not None and info["time"] - slow_since > STUCK_SECONDS:
                end_reason = "stuck"
                break
        frames = writer.count
        trajectory = _trajectory_info(env, controller, name, index, env_seed, frames, end_reason, np.array(progress))
        if frames < MIN_TRAJECTORY_FRAMES:
            writer.abort()
            return {**trajectory, "dropped": True}
        position, yaw = np.array(positions), np.array(yaws)
        writer.commit(position, yaw, trajectory)
        return trajectory
    except BaseException:
        writer.abort()
        raise


def _trajectory_info(env: Any, controller: Any, name: str, index: int, env_seed: int, frames: int,
                     end_reason: str, progress: np.ndarray) -> dict:
    progress = np.maximum.accumulate(progress)  # projection jitter must not unsort it

    def frame_at(s: float) -> int:
        return int(np.searchsorted(progress, s, side="left"))

    junctions = []
    for span in env.route_commands():
        start, end = frame_at(span["s_start"]), frame_at(span["s_end"])
        if start < frames:
            junctions.append({"command": span["command"], "choice": span["choice"], "junction": span["junction"],
                              "start_frame": start, "end_frame": end})
    reached = int(env.route.lane_of_sample[min(int(np.searchsorted(env.route.s, progress[-1])), len(env.route.s) - 1)])
    recovery, perturbations = [], []
    for window in controller.windows:
        start = int(np.floor(window["t_start"] * FPS + 1e-6)) + 1  # first frame captured after it began
        if start >= frames:
            continue
        end_perturb = int(np.ceil(window["t_end"] * FPS - 1e-6))
        done = window["t_recovered"]
        end = frames if done is None else max(int(np.ceil(done * FPS - 1e-6)), start + 1)
        perturbations.append({"start_frame": start, "end_frame": min(end_perturb, frames),
                              "steering": window["steer"]})
        recovery.append([start, min(end, frames)])
    return {"name": name, "index": index, "env_seed": env_seed, "length": frames, "end_reason": end_reason,
            "route": [list(lane) for lane in env.route.lanes[: reached + 1]],
            "commands": [j["command"] for j in junctions if j["choice"]], "junctions": junctions,
            "recovery_windows": recovery, "perturbations": perturbations}


def _job(args: tuple) -> dict:
    config_dict, seed, index, length, root, name, image_size = args
    return collect_trajectory(TownConfig.from_dict(config_dict), seed, index, length, Path(root), name,
                              tuple(image_size))


def collect_dataset(town: TownConfig | str | dict, out_dir: str | Path, hours: float, seed: int,
                    progress: bool = True, test_fraction: float = 0.1, *, trajectory_frames: int = 240,
                    workers: int | None = None, image_size: tuple[int, int] = IMAGE_SIZE,
                    lock_timeout: float | None = None) -> Path:
    """Collect ``hours`` of 4 Hz autopilot driving in ``town`` into ``out_dir``; returns the dataset root.

    Deterministic for ``seed`` (also across processes and worker counts). Re-running the same call resumes an
    interrupted collection; a folder holding a different collection (or anything else) is refused. Another
    process writing the same folder is waited for (``lock_timeout`` seconds at most; None: as long as it takes).
    """
    from tqdm import tqdm

    config = resolve_town_config(town)
    root = Path(out_dir)
    total = int(round(hours * 3600 * FPS))
    lengths = plan_lengths(total, trajectory_frames)
    names = [f"{config.name}_s{seed}_{i:05d}" for i in range(len(lengths))]
    collection = {"format_version": FORMAT_VERSION, "collector_version": COLLECTOR_VERSION, "seed": int(seed),
                  "hours": float(hours), "total_frames": total, "trajectory_frames": int(trajectory_frames),
                  "test_fraction": float(test_fraction), "fps": FPS, "sim_hz": SIM_HZ,
                  "image_size": [int(image_size[0]), int(image_size[1])], "town": config.to_dict()}
    fingerprint = _fingerprint(collection)
    # one writer per dataset folder: a concurrent run of the same collection waits, and a rerun after a kill
    # never races a leftover writer
    with exclusive_writer(root, timeout=lock_timeout):
        meta = _claim(root, fingerprint, collection)
        if meta.get("status") == "complete":
            return root
        remove_temporaries(root)
        infos: dict[str, dict] = {}
        bar = tqdm(total=total, unit="frame", desc=f"collect {config.name}", disable=not progress)
        workers = workers if workers is not None else min(2, os.cpu_count() or 1)
        try:
            # trajectories that end early (collision, stuck) are topped up with extra ones, continuing the index
            # sequence; every round depends only on earlier (deterministic) results, so resuming replays it exactly
            for round_ in range(MAX_ROUNDS):
                _run_round(config, seed, root, names, lengths, infos, image_size, workers, bar)
                deficit = total - sum(infos[n]["length"] for n in names if not infos[n].get("dropped"))
                if deficit < MIN_TRAJECTORY_FRAMES or round_ == MAX_ROUNDS - 1:
                    break
                extra = plan_lengths(deficit, trajectory_frames)
                start = len(names)
                names += [f"{config.name}_s{seed}_{i:05d}" for i in range(start, start + len(extra))]
                lengths += extra
                bar.total += sum(extra)
        finally:
            bar.close()
        kept = [n for n in names if not infos[n].get("dropped")]
        train, test = split_names(names, seed, test_fraction)
        train, test = [n for n in train if n in kept], [n for n in test if n in kept]
        write_split(root, "train", train)
        write_split(root, "test", test)
        meta.update({"status": "complete", "total_frames": int(sum(infos[n]["length"] for n in kept)),
                     "dropped": [n for n in names if n not in kept], "splits": {"train": train, "test": test},
                     "trajectories": {n: infos[n] for n in kept}})
        write_json_atomic(root / META_FILE, meta)
        return root


def _run_round(config: TownConfig, seed: int, root: Path, names: list[str], lengths: list[int], infos: dict,
               image_size: tuple[int, int], workers: int, bar: Any) -> None:
    """Collect the listed trajectories not yet in ``infos`` (reading finished ones back from disk)."""
    jobs = []
    for i, (name, length) in enumerate(zip(names, lengths)):
        if name in infos:
            continue
        info_path = root / name / INFO_FILE
        if info_path.is_file():
            infos[name] = json.loads(info_path.read_text())
            bar.update(length)
        else:
            jobs.append((config.to_dict(), int(seed), i, length, str(root), name, tuple(image_size)))
    workers = min(workers, len(jobs))
    if workers <= 1:
        results = map(_job, jobs)
    else:
        # fork: no re-import of an unguarded __main__, no start-up cost; workers use numpy / PIL only
        method = "fork" if "fork" in get_all_start_methods() else "spawn"
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=get_context(method),
                                   initializer=die_with_parent, initargs=(os.getpid(),))
        results = pool.map(_job, jobs)
    try:
        for result in results:
            infos[result["name"]] = result
            bar.update(lengths[result["index"]])
    finally:
        if workers > 1:
            pool.shutdown(cancel_futures=True)


def _claim(root: Path, fingerprint: str, collection: dict) -> dict:
    """Create the root and its (incomplete) metadata, or check that an existing one is this same collection."""
    existing = read_meta(root) if root.is_dir() else None
    if existing is not None:
        if existing.get("fingerprint") != fingerprint:
            old = existing.get("collection", {})
            raise DatasetError(
                f"{root} already holds a different collection (town '{old.get('town', {}).get('name')}', "
                f"seed {old.get('seed')}, hours {old.get('hours')}); requested town "
                f"'{collection['town']['name']}', seed {collection['seed']}, hours {collection['hours']}. "
                "Use another out_dir or delete this one.")
        return existing
    if root.is_dir() and any(not p.name.startswith(".") for p in root.iterdir()):
        raise DatasetError(f"{root} is not empty and has no {META_FILE}: refusing to collect into it")
    root.mkdir(parents=True, exist_ok=True)
    town = collection["town"]
    meta = {"format": "vint_adapt", "format_version": FORMAT_VERSION, "status": "incomplete",
            "fingerprint": fingerprint, "fps": FPS, "metric_waypoint_spacing": town["cruise_speed"] / FPS,
            "image_size": collection["image_size"], "town_name": town["name"], "town_role": town["role"],
            "town": town, "collection": collection}
    write_json_atomic(root / META_FILE, meta)
    return meta
