"""Collecting autopilot datasets: layout, metadata, labels, determinism, kill / resume, refusal."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import numpy as np
import pytest

from vint_adapt.data.format import META_FILE, DatasetError, load_dataset, scan_trajectory
from vint_adapt.safe_pickle import load_data_pickle
from vint_adapt.sim.collect import collect_dataset, plan_lengths

HOURS, TRAJ_FRAMES, SEED = 0.02, 48, 0  # 288 frames in 6 trajectories
REPO = Path(__file__).resolve().parents[1]


def _collect_cmd(out: Path, hours: float, frames: int) -> list[str]:
    code = ("from vint_adapt.sim.collect import collect_dataset; "
            f"collect_dataset('target', {str(out)!r}, hours={hours}, seed={SEED}, progress=False, "
            f"trajectory_frames={frames}, workers=1)")
    return [sys.executable, "-c", code]


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file() and ".vint_adapt_cache" not in p.parts}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("collect") / "target"
    return collect_dataset("target", root, hours=HOURS, seed=SEED, progress=False, trajectory_frames=TRAJ_FRAMES,
                           workers=2)


@pytest.fixture(scope="module")
def meta(dataset) -> dict:
    return json.loads((dataset / META_FILE).read_text())


def test_layout_and_metadata(dataset, meta):
    train = (dataset / "train" / "traj_names.txt").read_text().split()
    test = (dataset / "test" / "traj_names.txt").read_text().split()
    assert len(train) == 5 and len(test) == 1 and not set(train) & set(test)
    assert meta["status"] == "complete" and meta["fps"] == 4 and meta["image_size"] == [64, 85]
    assert meta["metric_waypoint_spacing"] == pytest.approx(meta["town"]["cruise_speed"] / 4)
    assert meta["town"]["name"] == "target" and meta["total_frames"] == int(HOURS * 3600 * 4)
    for name in train + test:
        scan = scan_trajectory(dataset / name)
        info = meta["trajectories"][name]
        assert len(scan.frames) == info["length"]
        data = load_data_pickle(str(dataset / name / "traj_data.pkl"))
        assert data["position"].dtype == np.float64 and data["position"].shape == (info["length"], 2)
        assert data["yaw"].shape == (info["length"],)
        steps = np.linalg.norm(np.diff(data["position"], axis=0), axis=1)
        assert steps.max() < 1.2 * meta["metric_waypoint_spacing"]  # 4 Hz poses at cruise speed or slower
    assert not [p for p in dataset.iterdir() if p.name.startswith(".tmp-")]


def test_plan_lengths_exact_total():
    assert sum(plan_lengths(14400, 240)) == 14400
    assert plan_lengths(245, 240) == [245] and plan_lengths(250, 240) == [240, 10]
    assert plan_lengths(100, 48) == [48, 52]


def test_loader_reads_collection(dataset, meta):
    trajs = load_dataset(dataset, "train")
    assert sum(len(t) for t in trajs) + sum(len(t) for t in load_dataset(dataset, "test")) == meta["total_frames"]
    frames = trajs[0].frames
    assert frames.shape[1:] == (64, 85, 3) and frames.std() > 15
    assert trajs[0].info["route"] and trajs[0].metric_waypoint_spacing == meta["metric_waypoint_spacing"]
    # the drives of a collection share their town's world frame, and say so (data.cross_drive pairs them)
    assert {t.info["town"] for t in trajs} == {"target"}
    # their top-down frames' scale as loaded (data.lateral_shift moves them by whole pixels), resize included
    assert {t.info["topdown_metres_per_pixel"] for t in trajs} == {0.4}
    half = load_dataset(dataset, "train", image_size=(32, 42))
    assert half[0].info["topdown_metres_per_pixel"] == pytest.approx(0.4 * 85 / 42)


def test_all_commands_and_recoveries_occur(meta):
    infos = list(meta["trajectories"].values())
    commands = {c for info in infos for c in info["commands"]}
    assert commands == {"left", "right", "straight"}
    windows = [w for info in infos for w in info["recovery_windows"]]
    assert len(windows) >= 2
    for info in infos:
        for start, end in info["recovery_windows"]:
            assert 0 < start < end <= info["length"]
        assert len(info["perturbations"]) == len(info["recovery_windows"])


def test_left_turn_is_positive_yaw_change(dataset, meta):
    seen = {"left": 0, "right": 0}
    for name, info in meta["trajectories"].items():
        yaw = np.unwrap(load_data_pickle(str(dataset / name / "traj_data.pkl"))["yaw"])
        for junction in info["junctions"]:
            start, end = junction["start_frame"], junction["end_frame"]
            if junction["command"] in seen and start >= 1 and end < info["length"]:
                change = yaw[end] - yaw[start - 1]
                if junction["command"] == "left":
                    assert change > 1.0
                else:
                    assert change < -1.0
                seen[junction["command"]] += 1
    assert seen["left"] and seen["right"]


def test_deterministic_across_processes(tmp_path, dataset):
    """A fresh interpreter (different hash seed, one worker) writes byte-identical files; so does a resume."""
    out = tmp_path / "again"
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    proc = subprocess.Popen(_collect_cmd(out, HOURS, TRAJ_FRAMES), cwd=REPO, env=env)
    # kill it as soon as its first trajectory is complete
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        if any(p.is_dir() and not p.name.startswith(".") for p in out.glob("target_*")):
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    meta = json.loads((out / META_FILE).read_text())
    if meta["status"] != "complete":  # the usual case: killed mid-way
        with pytest.raises(DatasetError, match="incomplete"):
            load_dataset(out)
    for folder in out.glob("target_*"):  # what exists is whole
        info = json.loads((folder / "vint_adapt_info.json").read_text())
        assert len(scan_trajectory(folder).frames) == info["length"]
    first = sorted(p.name for p in out.glob("target_*"))
    assert first
    for name in first:
        assert _files(out / name) == _files(dataset / name)
    collect_dataset("target", out, hours=HOURS, seed=SEED, progress=False, trajectory_frames=TRAJ_FRAMES, workers=1)
    assert _files(out) == _files(dataset)


def test_resume_after_simulated_kill(tmp_path, dataset):
    """A half-written temp folder and a missing trajectory are cleaned up / redone on re-run."""
    out = tmp_path / "copy"
    subprocess.run(["cp", "-a", str(dataset), str(out)], check=True)
    meta = json.loads((out / META_FILE).read_text())
    victim = sorted(meta["trajectories"])[2]
    subprocess.run(["rm", "-rf", str(out / victim), str(out / "train"), str(out / "test"),
                    str(out / ".vint_adapt_cache")], check=True)
    partial = out / f".tmp-{victim}.999"
    partial.mkdir()
    (partial / "0.jpg").write_bytes((dataset / victim / "0.jpg").read_bytes())
    for key in ("splits", "trajectories", "dropped", "total_frames"):
        meta.pop(key, None)
    meta["status"] = "incomplete"
    (out / META_FILE).write_text(json.dumps(meta))
    with pytest.raises(DatasetError, match="incomplete"):
        load_dataset(out)
    collect_dataset("target", out, hours=HOURS, seed=SEED, progress=False, trajectory_frames=TRAJ_FRAMES, workers=1)
    assert not partial.exists()
    assert _files(out) == _files(dataset)


def test_refuses_other_collection(dataset, tmp_path):
    with pytest.raises(DatasetError, match="different collection"):
        collect_dataset("target", dataset, hours=HOURS, seed=SEED + 1, progress=False, trajectory_frames=TRAJ_FRAMES)
    (tmp_path / "stuff.txt").write_text("mine")
    with pytest.raises(DatasetError, match="not empty"):
        collect_dataset("target", tmp_path, hours=0.005, seed=0, progress=False)


def test_no_sample_learns_from_a_perturbed_step(dataset, meta):
    """Labels are the executed future: samples whose label covers injected steering are dropped."""
    from vint_adapt.data.dataset import ViNTDataset
    from vint_adapt.registry import get_task

    trajectories = load_dataset(dataset, split="train") + load_dataset(dataset, split="test")
    task = get_task("position")()
    kept = ViNTDataset(trajectories, task)
    everything = ViNTDataset(trajectories, task, skip_perturbed=False)
    assert 0 < len(kept) < len(everything)
    horizon = kept.config.len_traj_pred
    for sample in kept.samples:
        for p in trajectories[sample.traj_index].info["perturbations"]:
            first, last = p["start_frame"] - 1, p["end_frame"] - 1
            assert not (sample.curr_time <= last and sample.curr_time + horizon > first)
    dropped = {(s.traj_index, s.curr_time) for s in everything.samples} - {(s.traj_index, s.curr_time) for s in kept.samples}
    assert len(dropped) == len(everything) - len(kept)
