"""Linear probes (vint_adapt.probes): the ridge algebra, and on data whose frames show the turn, the pixel
probe finds the steering that an untrained model's tokens and prediction do not carry."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from vint_adapt.data.format import META_FILE, TrajectoryWriter, write_json_atomic, write_split
from vint_adapt.diagnostics import split_batches
from vint_adapt.model.vint import ViNT
from vint_adapt.probes import main, probe, ridge_predict, run_probes
from vint_adapt.registry import get_adapter
from vint_adapt.training.build import save_model

SMALL = dict(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)
TURNS = (-0.12, -0.08, -0.04, 0.0, 0.04, 0.08, 0.12, -0.1, 0.1, -0.02, 0.06)


def turning_dataset(root: Path) -> Path:
    """Drives along arcs of different curvature whose frames' brightness tells the curvature (as the road
    ahead does in a top-down view); the last three arcs are the test split."""
    rng = np.random.default_rng(0)
    names = []
    for k, turn in enumerate(TURNS):
        writer = TrajectoryWriter(root, f"arc_{k}")
        yaw = turn * np.arange(20)
        position = np.cumsum(0.5 * np.stack([np.cos(yaw), np.sin(yaw)], axis=1), axis=0)
        for _ in range(20):
            level = 128 + 800 * turn
            writer.add_frame(np.clip(level + rng.normal(0, 8, (64, 85, 3)), 0, 255).astype(np.uint8))
        writer.commit(position, yaw)
        names.append(f"arc_{k}")
    write_split(root, "train", names[:-3])
    write_split(root, "test", names[-3:])
    write_json_atomic(root / META_FILE, {"metric_waypoint_spacing": 0.5})
    return root


@pytest.fixture(scope="module")
def data_root(tmp_path_factory) -> Path:
    return turning_dataset(tmp_path_factory.mktemp("probes") / "data")


def gps_model() -> ViNT:
    torch.manual_seed(0)
    model = ViNT(**SMALL)
    model.set_goal_encoder(get_adapter("gps")(token_dim=model.obs_encoding_size))
    return model.eval()


def test_ridge_recovers_a_linear_map_and_its_dual_form_is_the_primal() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=(300, 6))
    y = x @ rng.normal(size=(6, 2)) + 0.01 * rng.normal(size=(300, 2))
    fit = probe(x[:200], y[:200], x[200:], y[200:])
    assert fit["r2"] > 0.99 and fit["features"] == 6
    noise = probe(x[:200], rng.normal(size=(200, 2)), x[200:], rng.normal(size=(100, 2)))
    assert noise["r2"] < 0.05  # nothing to find: no better than the constant
    wide = rng.normal(size=(20, 50))  # more features than samples: solved in the dual
    target, query = rng.normal(size=(20, 3)), rng.normal(size=(5, 50))
    mean, scale = wide.mean(0), wide.std(0) + 1e-6
    a = (wide - mean) / scale
    primal = np.linalg.solve(a.T @ a + 0.5 * 20 * np.eye(50), a.T @ (target - target.mean(0)))
    expected = ((query - mean) / scale) @ primal + target.mean(0)
    assert np.allclose(ridge_predict(wide, target, query, 0.5), expected, atol=1e-8)


def test_the_pixel_probe_finds_the_turn_an_untrained_model_misses(data_root: Path) -> None:
    model = gps_model()
    train = split_batches(str(data_root), "train", "position", 1, 3, batch_size=16)
    test = split_batches(str(data_root), "test", "position", 1, 3, batch_size=16)
    results = run_probes(model, train, test)
    assert {"constant", "model", "pixels", "pixels+motion", "encoder map", "encoder pooled", "decoder tokens",
            "transformer out"} <= set(results)
    assert results["constant"]["samples_test"] > 20 and results["constant"]["mse"] > 0
    assert results["pixels"]["r2"] > 0.8  # brightness is linear in the curvature, so in the lateral labels
    assert results["model"]["r2"] < 0.2  # random weights do not steer by it
    assert results["pixels"]["features"] == 3 * 16 * 21


def test_cli_writes_every_probe(data_root: Path, tmp_path: Path) -> None:
    path = save_model(tmp_path / "m" / "model.pt", gps_model(), {"name": "gps", "kwargs": {}})
    out = tmp_path / "probes.json"
    assert main([str(path), "--data", str(data_root), "--goal", "position", "--train-samples", "60",
                 "--out", str(out)]) == 0
    figures = json.loads(out.read_text())
    assert figures["constant"]["samples_train"] <= 60 and figures["pixels"]["r2"] > 0.5
    assert all(np.isfinite(row["mse"]) for row in figures.values())
