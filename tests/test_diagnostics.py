"""Open-loop steering diagnostics: lateral agreement and how much a model's steering depends on its frames."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from vint_adapt.data.format import META_FILE, TrajectoryWriter, write_json_atomic, write_split
from vint_adapt.data.transforms import normalize_frames
from vint_adapt.diagnostics import main, split_batches, steering_diagnostics
from vint_adapt.model.vint import ViNT
from vint_adapt.registry import get_adapter
from vint_adapt.training.batchnorm import recalibrate_batchnorm
from vint_adapt.training.build import save_model

SMALL = dict(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)


def curvy_dataset(root: Path) -> Path:
    """Two random-frame drives along arcs (left and right), so lateral labels vary."""
    rng = np.random.default_rng(0)
    names = []
    for k, turn in enumerate((0.08, -0.06)):
        writer = TrajectoryWriter(root, f"arc_{k}")
        yaw = turn * np.arange(25)
        position = np.cumsum(0.5 * np.stack([np.cos(yaw), np.sin(yaw)], axis=1), axis=0)
        for _ in range(25):
            writer.add_frame(rng.integers(0, 255, (64, 85, 3), dtype=np.uint8))
        writer.commit(position, yaw)
        names.append(f"arc_{k}")
    write_split(root, "train", [])
    write_split(root, "test", names)
    write_json_atomic(root / META_FILE, {"metric_waypoint_spacing": 0.5})
    return root


@pytest.fixture(scope="module")
def data_root(tmp_path_factory) -> Path:
    return curvy_dataset(tmp_path_factory.mktemp("diag") / "data")


@pytest.fixture(scope="module")
def batches(data_root: Path) -> list:
    return split_batches(str(data_root), "test", "position", SMALL["context_size"], SMALL["len_traj_pred"], batch_size=8)


def gps_model(seed: int = 0) -> ViNT:
    torch.manual_seed(seed)
    model = ViNT(**SMALL)
    model.set_goal_encoder(get_adapter("gps")(token_dim=model.obs_encoding_size))
    return model.eval()


def calibrated(model: ViNT, batches: list) -> ViNT:
    """BN statistics of these weights (a fresh EfficientNet in eval mode maps every frame to the same features)."""
    recalibrate_batchnorm(model, batches, lambda b: model(normalize_frames(b["obs"]), b["goal"]))
    return model.eval()


def test_a_model_blind_to_its_frames_has_zero_vision_reliance(batches) -> None:
    model = calibrated(gps_model(), batches)
    seeing = steering_diagnostics(model, batches)
    assert seeing["vision_reliance"] > 1e-4 and seeing["samples"] > 10
    with torch.no_grad():  # every frame now gives the same observation tokens
        model.compress_obs_enc.weight.zero_()
    blind = steering_diagnostics(model, batches)
    assert blind["vision_reliance"] < 1e-6
    assert blind["samples"] == seeing["samples"]
    assert -1.0 <= seeing["lateral_corr"] <= 1.0 and seeing["label_mean_abs"] > 0.05  # the arcs do turn


def test_cli_compares_models_on_the_same_samples(data_root: Path, tmp_path: Path) -> None:
    root = data_root
    paths = []
    for seed in (0, 1):
        model = calibrated(gps_model(seed), split_batches(str(root), "test", "position", 1, 3, batch_size=8))
        paths.append(save_model(tmp_path / f"m{seed}" / "model.pt", model, {"name": "gps", "kwargs": {}}))
    out = tmp_path / "diag.json"
    assert main([str(p) for p in paths] + ["--data", str(root), "--out", str(out)]) == 0
    figures = json.loads(out.read_text())
    assert len(figures) == 2 and len({f["samples"] for f in figures.values()}) == 1
    assert figures[str(paths[0])]["vision_reliance"] != figures[str(paths[1])]["vision_reliance"]


def test_per_waypoint_lateral_error_in_metres(batches) -> None:
    model = calibrated(gps_model(), batches)
    units = steering_diagnostics(model, batches)
    metres = steering_diagnostics(model, batches, metres_per_unit=2.0)
    assert len(units["lateral_error_m"]) == len(units["lateral_bias_m"]) == SMALL["len_traj_pred"]
    assert np.allclose(metres["lateral_error_m"], 2 * np.array(units["lateral_error_m"]), atol=2e-4)
    assert np.all(np.array(units["lateral_error_m"]) >= np.abs(units["lateral_bias_m"]) - 1e-4)
    # the left arc turns 0.24 rad over 3 waypoints (beyond 0.2), the right one 0.18: about half the samples turn
    assert 0.2 < units["turning_share"] < 0.8 and len(units["turning_lateral_error_m"]) == SMALL["len_traj_pred"]


def test_distance_head_metrics_score_an_ideal_a_reversed_and_a_blind_head() -> None:
    from vint_adapt.training.metrics import DistanceHeadMetrics

    label = torch.tensor([1.0, 3.0, 5.0, 8.0, 20.0, 20.0])
    negative = torch.tensor([False, False, False, False, True, True])
    metrics = DistanceHeadMetrics("val/")
    metrics.update(label[:3], label[:3], negative[:3])  # batches add up
    metrics.update(label[3:], label[3:], negative[3:])
    ideal = metrics.compute()
    assert ideal["val/dist_mae"] == 0 and ideal["val/dist_spearman"] == pytest.approx(1.0)
    assert ideal["val/dist_negative_auc"] == pytest.approx(1.0)
    metrics.reset()
    metrics.update(21.0 - label, label, negative)  # far predicted near, near far
    reversed_ = metrics.compute()
    assert reversed_["val/dist_spearman"] == pytest.approx(-1.0) and reversed_["val/dist_negative_auc"] == pytest.approx(0.0)
    assert reversed_["val/dist_mae"] == pytest.approx(float((21.0 - 2 * label[:4]).abs().mean()))
    metrics.reset()
    metrics.update(torch.full((6,), 7.0), label, negative)  # a constant guess cannot rank or separate
    blind = metrics.compute()
    assert blind["val/dist_negative_auc"] == pytest.approx(0.5)


def test_distance_diagnostics_on_a_split(batches) -> None:
    from vint_adapt.diagnostics import distance_diagnostics

    figures = distance_diagnostics(calibrated(gps_model(), batches), batches)
    assert set(figures) == {"dist_mae", "dist_spearman", "dist_negative_auc", "dist_mae_constant_guess"}
    assert figures["dist_mae"] >= 0 and -1 <= figures["dist_spearman"] <= 1 and figures["dist_mae_constant_guess"] > 0
