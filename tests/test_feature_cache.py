"""Cached per-frame features train exactly like the image path with a frozen encoder; the cache invalidates."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from vint_adapt import ViNT
from vint_adapt.data.transforms import normalize_frames
from vint_adapt.model.feature_cache import (
    FrameFeatureCache,
    compute_frame_features,
    forward_from_features,
    gather_context,
)
from vint_adapt.model.freezing import freeze_obs_encoder, set_train_mode
from vint_adapt.registry import get_adapter



# compare the same attention kernels in both models (the switch is restored afterwards)
pytestmark = pytest.mark.usefixtures("no_mha_fastpath")

N_FRAMES, H, W = 10, 64, 85


def frames(seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, size=(N_FRAMES, H, W, 3), dtype=np.uint8)


def gps_model() -> ViNT:
    torch.manual_seed(0)
    model = ViNT(context_size=1, mha_num_attention_layers=1)
    model.set_goal_encoder(get_adapter("gps")(token_dim=512))
    return freeze_obs_encoder(model)


def windows(batch: int, step: int) -> torch.Tensor:
    """Context frame indices [B, 2] (oldest, current)."""
    g = torch.Generator().manual_seed(step)
    current = torch.randint(1, N_FRAMES, (batch,), generator=g)
    return torch.stack([current - 1, current], dim=1)


def images_for(frame_array: np.ndarray, index: torch.Tensor) -> torch.Tensor:
    chw = torch.from_numpy(frame_array).permute(0, 3, 1, 2)  # [N, 3, H, W] uint8
    return normalize_frames(chw[index].flatten(1, 2))  # [B, 3(P+1), H, W]


def train(model: ViNT, frame_array: np.ndarray, features: torch.Tensor | None, steps: int = 3) -> list[float]:
    trainable = [p for p in model.parameters() if p.requires_grad]
    assert trainable and not any(p.requires_grad for p in model.obs_encoder.parameters())
    opt = torch.optim.AdamW(trainable, lr=1e-3, weight_decay=0.01)
    set_train_mode(model, True)
    losses = []
    for step in range(steps):
        index = windows(4, step)
        goal = torch.randn(4, 2, generator=torch.Generator().manual_seed(100 + step))
        torch.manual_seed(1000 + step)  # same dropout masks on both paths
        if features is None:
            dist, actions = model(images_for(frame_array, index), goal)
        else:
            dist, actions = forward_from_features(model, gather_context(features, index), goal)
        loss = dist.square().mean() + actions.square().mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
    return losses


@pytest.mark.parametrize("dtype,tol", [(torch.float32, 1e-5), (torch.float16, 2e-3)])
def test_cached_training_matches_image_training(tmp_path, dtype, tol) -> None:
    data = frames()
    reference = train(gps_model(), data, None)
    model = gps_model()
    cache = FrameFeatureCache(tmp_path, dtype=dtype)
    features = cache.get_or_compute(model.obs_encoder, data, batch_size=4)
    assert features.shape == (N_FRAMES, 1280) and features.dtype == torch.float32
    cached = train(model, data, features)
    np.testing.assert_allclose(cached, reference, rtol=tol, atol=tol * 1e-2)
    # BN running statistics of the frozen encoder did not drift during "training"
    fresh = gps_model()
    for (k, v), v0 in zip(model.obs_encoder.state_dict().items(), fresh.obs_encoder.state_dict().values()):
        assert torch.equal(v, v0), k


def test_cache_hits_and_invalidation(tmp_path) -> None:
    model = gps_model()
    cache = FrameFeatureCache(tmp_path, dtype=torch.float32)
    data = frames()
    first = cache.get_or_compute(model.obs_encoder, data, batch_size=5)
    again = cache.get_or_compute(model.obs_encoder, data, batch_size=5)
    assert (cache.hits, cache.misses) == (1, 1) and torch.equal(first, again)
    assert len(list(tmp_path.glob("*.pt"))) == 1 and not list(tmp_path.glob("*.tmp"))
    # a fresh cache object over the same directory reads the stored entry
    other = FrameFeatureCache(tmp_path, dtype=torch.float32)
    assert torch.equal(other.get_or_compute(model.obs_encoder, data), first) and other.hits == 1
    # changed frames -> miss, different features
    changed = data.copy()
    changed[3, 0, 0, 0] ^= 0xFF
    feats_changed = cache.get_or_compute(model.obs_encoder, changed, batch_size=5)
    assert cache.misses == 2 and not torch.equal(feats_changed[3], first[3])
    torch.testing.assert_close(feats_changed[4], first[4])
    # changed weights (or BN statistics) -> miss
    with torch.no_grad():
        model.obs_encoder._bn1.running_mean += 0.5
    feats_weights = cache.get_or_compute(model.obs_encoder, data, batch_size=5)
    assert cache.misses == 3 and not torch.allclose(feats_weights, first)
    assert len(list(tmp_path.glob("*.pt"))) == 3


def test_features_equal_encoder_pooled_output_and_mode_restored() -> None:
    model = gps_model()
    model.train()
    data = frames()[:3]
    feats = compute_frame_features(model.obs_encoder, data)
    assert model.obs_encoder._dropout.training  # caller's mode restored
    model.eval()
    with torch.no_grad():
        chw = normalize_frames(torch.from_numpy(data).permute(0, 3, 1, 2))
        ref = model.obs_encoder._avg_pooling(model.obs_encoder.extract_features(chw)).flatten(1)
    torch.testing.assert_close(feats, ref, rtol=0, atol=1e-6)


def test_eval_forward_from_features_equals_forward() -> None:
    model = gps_model().eval()
    data = frames()
    index = windows(3, 0)
    goal = torch.randn(3, 2)
    features = compute_frame_features(model.obs_encoder, data)
    with torch.no_grad():
        d0, a0 = model(images_for(data, index), goal)
        d1, a1 = forward_from_features(model, gather_context(features, index), goal)
    torch.testing.assert_close(d1, d0, rtol=0, atol=1e-5)
    torch.testing.assert_close(a1, a0, rtol=0, atol=1e-5)


def test_a_frozen_encoder_runs_in_eval_mode_while_the_rest_trains() -> None:
    model = set_train_mode(gps_model(), True)
    assert not any(m.training for m in model.obs_encoder.modules())  # trunk and pooled dropout alike
    assert model.decoder.training and model.goal_encoder.training
    x = images_for(frames(), windows(2, 0))
    with torch.no_grad():
        torch.manual_seed(1)
        first = model.encode_observations(x)
        torch.manual_seed(2)
        second = model.encode_observations(x)
    torch.testing.assert_close(first, second, rtol=0, atol=0)  # no dropout draw reaches the frozen part


def test_features_of_a_read_only_memory_map_match_the_in_memory_frames_without_a_warning(tmp_path):
    """Datasets are read-only memory maps: features are the same as from a heap copy, and torch is not warned."""
    import warnings

    array = frames()
    path = tmp_path / "frames.npy"
    np.save(path, array)
    mapped = np.load(path, mmap_mode="r")
    assert not mapped.flags.writeable
    encoder = gps_model().obs_encoder
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from_map = compute_frame_features(encoder, mapped, batch_size=4)
    torch.testing.assert_close(from_map, compute_frame_features(encoder, array.copy(), batch_size=4))
    assert from_map.shape[0] == N_FRAMES


@pytest.mark.parametrize("bad", [np.zeros((2, H, W, 3), np.float32), np.zeros((H, W, 3), np.uint8),
                                 np.zeros((2, H, W, 4), np.uint8)])
def test_frames_that_are_not_uint8_rgb_stacks_are_refused_by_name(bad):
    with pytest.raises(ValueError, match=r"expected uint8 frames \[N, H, W, 3\]"):
        compute_frame_features(gps_model().obs_encoder, bad)
