"""Reading official-layout datasets: validation errors, metadata, and the packed frame cache."""

from __future__ import annotations

import json
import os
import pickle
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from vint_adapt.data.format import (META_FILE, DatasetError, TrajectoryWriter, load_dataset, write_json_atomic,
                                    write_split)


def make_dataset(root: Path, lengths=(10, 12), size=(64, 85), meta: dict | None = None) -> list[str]:
    """A small official-layout dataset written by hand (random frames, a straight drive)."""
    rng = np.random.default_rng(0)
    names = []
    for k, length in enumerate(lengths):
        writer = TrajectoryWriter(root, f"traj_{k}")
        for _ in range(length):
            writer.add_frame(rng.integers(0, 255, (*size, 3), dtype=np.uint8))
        position = np.stack([np.arange(length) * 0.5, np.zeros(length)], axis=1)
        writer.commit(position, np.zeros(length))
        names.append(f"traj_{k}")
    write_split(root, "train", names)
    write_split(root, "test", [])
    if meta is not None:
        write_json_atomic(root / META_FILE, meta)
    return names


def test_reads_users_dataset_with_spacing(tmp_path):
    make_dataset(tmp_path)
    trajs = load_dataset(tmp_path, "train", metric_waypoint_spacing=0.5)
    assert [t.name for t in trajs] == ["traj_0", "traj_1"]
    assert trajs[0].frames.shape == (10, 64, 85, 3) and trajs[0].frames.dtype == np.uint8
    assert isinstance(trajs[0].frames.base, np.memmap) or isinstance(trajs[0].frames, np.memmap)
    assert trajs[0].position.dtype == np.float64 and trajs[0].position.shape == (10, 2)
    assert trajs[1].fps == 4.0 and trajs[1].metric_waypoint_spacing == 0.5
    assert load_dataset(tmp_path, "test", metric_waypoint_spacing=0.5) == []


def test_frames_match_jpegs(tmp_path):
    make_dataset(tmp_path)
    trajs = load_dataset(tmp_path, metric_waypoint_spacing=0.5)
    expected = np.asarray(Image.open(tmp_path / "traj_1" / "3.jpg").convert("RGB"))
    np.testing.assert_array_equal(trajs[1].frames[3], expected)


def test_unknown_spacing_is_a_clear_error(tmp_path):
    make_dataset(tmp_path)
    with pytest.raises(DatasetError, match="metric_waypoint_spacing"):
        load_dataset(tmp_path)


def test_meta_supplies_spacing_fps_and_info(tmp_path):
    make_dataset(tmp_path, meta={"status": "complete", "fps": 5, "metric_waypoint_spacing": 1.5,
                                 "trajectories": {"traj_0": {"commands": ["left"]}}})
    trajs = load_dataset(tmp_path)
    assert trajs[0].metric_waypoint_spacing == 1.5 and trajs[0].fps == 5.0
    assert trajs[0].info == {"commands": ["left"]} and trajs[1].info == {}


def test_incomplete_collection_refused(tmp_path):
    make_dataset(tmp_path, meta={"status": "incomplete", "metric_waypoint_spacing": 1.0})
    with pytest.raises(DatasetError, match="incomplete"):
        load_dataset(tmp_path)


def _expect(tmp_path: Path, match: str, *needles: str, **kwargs) -> None:
    with pytest.raises(DatasetError, match=match) as info:
        load_dataset(tmp_path, metric_waypoint_spacing=0.5, **kwargs)
    for needle in needles:
        assert needle in str(info.value)


def test_missing_frame(tmp_path):
    make_dataset(tmp_path)
    (tmp_path / "traj_1" / "4.jpg").unlink()
    _expect(tmp_path, "missing", "traj_1", "4.jpg")


def test_extra_frame(tmp_path):
    make_dataset(tmp_path)
    Image.new("RGB", (85, 64)).save(tmp_path / "traj_0" / "10.jpg")
    _expect(tmp_path, "beyond", "traj_0", "10.jpg")


def test_pose_length_mismatch(tmp_path):
    make_dataset(tmp_path)
    with open(tmp_path / "traj_0" / "traj_data.pkl", "wb") as handle:
        pickle.dump({"position": np.zeros((8, 2)), "yaw": np.zeros(9)}, handle)
    _expect(tmp_path, "position must be", "traj_0")


def test_fewer_poses_than_frames(tmp_path):
    make_dataset(tmp_path)
    with open(tmp_path / "traj_0" / "traj_data.pkl", "wb") as handle:
        pickle.dump({"position": np.zeros((9, 2)), "yaw": np.zeros(9)}, handle)
    _expect(tmp_path, "frame count and pose length", "traj_0")


def test_non_finite_pose(tmp_path):
    make_dataset(tmp_path)
    position = np.zeros((10, 2))
    position[6, 1] = np.nan
    with open(tmp_path / "traj_0" / "traj_data.pkl", "wb") as handle:
        pickle.dump({"position": position, "yaw": np.zeros(10)}, handle)
    _expect(tmp_path, "non-finite pose at frame 6", "traj_0")


def test_unreadable_image(tmp_path):
    make_dataset(tmp_path)
    (tmp_path / "traj_1" / "2.jpg").write_bytes(b"not a jpeg at all")
    _expect(tmp_path, "unreadable image", "traj_1", "2.jpg")


def test_too_short_trajectory(tmp_path):
    make_dataset(tmp_path, lengths=(10, 3))
    _expect(tmp_path, "fewer than the minimum", "traj_1")


def test_missing_split_file(tmp_path):
    make_dataset(tmp_path)
    (tmp_path / "train" / "traj_names.txt").unlink()
    _expect(tmp_path, "missing split file", "train")


def test_listed_name_without_folder(tmp_path):
    make_dataset(tmp_path)
    write_split(tmp_path, "train", ["traj_0", "ghost"])
    _expect(tmp_path, "does not exist", "ghost")


def test_missing_traj_data(tmp_path):
    make_dataset(tmp_path)
    (tmp_path / "traj_0" / "traj_data.pkl").unlink()
    _expect(tmp_path, "missing traj_data.pkl", "traj_0")


def test_malicious_pickle_is_not_executed(tmp_path):
    make_dataset(tmp_path)
    marker = tmp_path / "pwned"

    class Evil:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    with open(tmp_path / "traj_0" / "traj_data.pkl", "wb") as handle:
        pickle.dump({"position": Evil(), "yaw": np.zeros(10)}, handle)
    _expect(tmp_path, "unreadable", "traj_0")
    assert not marker.exists()


def test_missing_root(tmp_path):
    with pytest.raises(DatasetError, match="does not exist"):
        load_dataset(tmp_path / "nope", metric_waypoint_spacing=1.0)


def test_yaw_column_and_resize(tmp_path):
    make_dataset(tmp_path, size=(120, 160))
    with open(tmp_path / "traj_0" / "traj_data.pkl", "wb") as handle:
        pickle.dump({"position": np.zeros((10, 2)), "yaw": np.zeros((10, 1))}, handle)
    trajs = load_dataset(tmp_path, metric_waypoint_spacing=0.5, image_size=(64, 85))
    assert trajs[0].frames.shape == (10, 64, 85, 3) and trajs[0].yaw.shape == (10,)


def test_cache_reused_then_rebuilt_when_source_changes(tmp_path):
    make_dataset(tmp_path)
    cache = tmp_path / "cache"
    first = load_dataset(tmp_path, metric_waypoint_spacing=0.5, cache_dir=cache)
    files = sorted(cache.glob("*.npy"))
    assert len(files) == 1
    stamp = files[0].stat().st_mtime_ns
    load_dataset(tmp_path, metric_waypoint_spacing=0.5, cache_dir=cache)
    assert sorted(cache.glob("*.npy")) == files and files[0].stat().st_mtime_ns == stamp  # reused
    before = np.array(first[0].frames[0])
    Image.new("RGB", (85, 64), (250, 10, 10)).save(tmp_path / "traj_0" / "0.jpg")
    again = load_dataset(tmp_path, metric_waypoint_spacing=0.5, cache_dir=cache)
    after = np.array(again[0].frames[0])
    assert not np.array_equal(before, after) and abs(int(after[..., 0].mean()) - 250) < 8
    assert len(list(cache.glob("*.npy"))) == 1 and sorted(cache.glob("*.npy")) != files  # one file per split
    assert not list(cache.glob(".tmp-*"))


def test_default_cache_in_root_and_readonly_memmap(tmp_path):
    make_dataset(tmp_path)
    trajs = load_dataset(tmp_path, metric_waypoint_spacing=0.5)
    assert list((tmp_path / ".vint_adapt_cache").glob("train-*.npy"))
    with pytest.raises(ValueError):
        trajs[0].frames[0, 0, 0, 0] = 1


def test_writer_is_atomic(tmp_path):
    writer = TrajectoryWriter(tmp_path, "t")
    writer.add_frame(np.zeros((64, 85, 3), np.uint8))
    assert not (tmp_path / "t").exists()  # nothing visible until commit
    writer.commit(np.zeros((1, 2)), np.zeros(1), {"a": 1})
    assert (tmp_path / "t" / "traj_data.pkl").is_file()
    assert json.loads((tmp_path / "t" / "vint_adapt_info.json").read_text()) == {"a": 1}
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]
