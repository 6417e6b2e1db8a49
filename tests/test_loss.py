"""The official ViNT loss against a hand computation, metric aggregation, and frame normalisation."""

import math

import pytest
import torch

from vint_adapt.data.transforms import IMAGENET_MEAN, IMAGENET_STD, frames_to_channels, normalize_frames
from vint_adapt.training.loss import compute_losses, loss_keys
from vint_adapt.training.metrics import make_loss_metrics


def _cos(a, b):
    dot = sum(x * y for x, y in zip(a, b))
    return dot / max(math.sqrt(sum(x * x for x in a)) * math.sqrt(sum(y * y for y in b)), 1e-8)


def _hand_losses(dist_pred, dist_label, pred, label, mask, alpha):
    batch, horizon = len(pred), len(pred[0])
    dist_loss = sum((p - l) ** 2 for p, l in zip(dist_pred, dist_label)) / batch

    def masked(per_sample):
        return (sum(v * m for v, m in zip(per_sample, mask)) / batch) / (sum(mask) / batch + 1e-2)

    mse = [sum((p - l) ** 2 for pw, lw in zip(pred[b], label[b]) for p, l in zip(pw, lw)) / (horizon * 4)
           for b in range(batch)]
    way = [sum(_cos(pred[b][h][:2], label[b][h][:2]) for h in range(horizon)) / horizon for b in range(batch)]
    orien = [sum(_cos(pred[b][h][2:], label[b][h][2:]) for h in range(horizon)) / horizon for b in range(batch)]
    flat = lambda rows, sl: [v for row in rows for v in row[sl]]  # noqa: E731
    multi_way = [_cos(flat(pred[b], slice(0, 2)), flat(label[b], slice(0, 2))) for b in range(batch)]
    multi_orien = [_cos(flat(pred[b], slice(2, 4)), flat(label[b], slice(2, 4))) for b in range(batch)]
    action_loss = masked(mse)
    return {
        "dist_loss": dist_loss,
        "action_loss": action_loss,
        "total_loss": alpha * 1e-2 * dist_loss + (1 - alpha) * action_loss,
        "action_waypts_cos_sim": masked(way),
        "multi_action_waypts_cos_sim": masked(multi_way),
        "action_orien_cos_sim": masked(orien),
        "multi_action_orien_cos_sim": masked(multi_orien),
    }


@pytest.fixture
def batch():
    g = torch.Generator().manual_seed(3)
    return {
        "dist_pred": torch.randn(3, 1, generator=g) * 5 + 10,
        "dist_label": torch.tensor([4.0, 20.0, 9.0]),
        "action_pred": torch.randn(3, 2, 4, generator=g),
        "action_label": torch.randn(3, 2, 4, generator=g),
        "action_mask": torch.tensor([1.0, 0.0, 1.0]),
    }


@pytest.mark.parametrize("alpha", [0.5, 0.2])
def test_loss_matches_hand_computation(batch, alpha):
    got = compute_losses(**batch, alpha=alpha)
    expected = _hand_losses(
        batch["dist_pred"].squeeze(-1).tolist(), batch["dist_label"].tolist(), batch["action_pred"].tolist(),
        batch["action_label"].tolist(), batch["action_mask"].tolist(), alpha,
    )
    assert set(got) == set(expected) == set(loss_keys(True))
    for key, value in expected.items():
        assert got[key].item() == pytest.approx(value, rel=1e-5, abs=1e-6), key


def test_loss_gradients_and_masking(batch):
    pred = batch["action_pred"].clone().requires_grad_(True)
    dist = batch["dist_pred"].clone().requires_grad_(True)
    losses = compute_losses(dist, batch["dist_label"], pred, batch["action_label"], batch["action_mask"])
    losses["total_loss"].backward()
    assert pred.grad[1].abs().sum() == 0 and pred.grad[0].abs().sum() > 0  # masked sample gets no gradient
    assert dist.grad.abs().sum() > 0
    none = compute_losses(batch["dist_pred"], batch["dist_label"], batch["action_pred"], batch["action_label"],
                          torch.zeros(3))
    assert none["action_loss"].item() == 0.0
    assert none["total_loss"].item() == pytest.approx(0.5 * 1e-2 * none["dist_loss"].item(), rel=1e-6)


def test_loss_without_angle_has_no_orientation(batch):
    got = compute_losses(batch["dist_pred"], batch["dist_label"], batch["action_pred"][..., :2],
                         batch["action_label"][..., :2], batch["action_mask"], learn_angle=False)
    assert set(got) == set(loss_keys(False)) and "action_orien_cos_sim" not in got


def test_metrics_aggregate_two_batches(batch):
    metrics = make_loss_metrics("val/")
    first = compute_losses(**batch)
    second_batch = {k: v[:2] for k, v in batch.items()}
    second_batch["action_mask"] = torch.tensor([1.0, 1.0])
    second = compute_losses(**second_batch)
    metrics.update(first, batch_size=3)
    metrics.update(second, batch_size=2)
    out = metrics.compute()
    assert set(out) == {f"val/{k}" for k in loss_keys(True)}
    for key in loss_keys(True):
        expected = (3 * first[key].item() + 2 * second[key].item()) / 5
        assert out[f"val/{key}"].item() == pytest.approx(expected, rel=1e-6), key
    metrics.reset()
    metrics.update(second, batch_size=2)
    assert metrics.compute()["val/dist_loss"].item() == pytest.approx(second["dist_loss"].item(), rel=1e-6)


def test_normalize_frames_per_frame_imagenet():
    frames = torch.zeros(2, 6, 2, 3, dtype=torch.uint8)
    frames[:, 3:] = 255  # second frame white
    out = normalize_frames(frames)
    assert out.dtype == torch.float32 and out.shape == frames.shape
    for c in range(3):
        assert out[0, c, 0, 0].item() == pytest.approx(-IMAGENET_MEAN[c] / IMAGENET_STD[c], rel=1e-6)
        assert out[1, 3 + c, 1, 2].item() == pytest.approx((1 - IMAGENET_MEAN[c]) / IMAGENET_STD[c], rel=1e-6)
    with pytest.raises(ValueError):
        normalize_frames(torch.zeros(1, 4, 2, 2, dtype=torch.uint8))


def test_frames_to_channels_keeps_rgb_order():
    import numpy as np

    frames = np.zeros((2, 2, 3, 3), dtype=np.uint8)
    frames[0, ..., 0] = 10  # red of the oldest frame
    frames[1, ..., 2] = 20  # blue of the newest frame
    out = frames_to_channels(frames)
    assert out.shape == (6, 2, 3) and out.dtype == torch.uint8
    assert out[:, 0, 0].tolist() == [10, 0, 0, 0, 0, 20]
