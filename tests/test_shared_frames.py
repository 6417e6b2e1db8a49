"""Window groups (data.window_group): batches of consecutive windows whose shared frames are encoded once.

The loss per sample must be exactly today's: in eval mode (no BN batch statistics, no dropout) outputs, loss
and gradients of the shared-frame path equal the per-sample path's.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tests.test_sampling import _coded_trajectory
from vint_adapt import ViNT
from vint_adapt.data import SamplingConfig, ViNTDataset
from vint_adapt.data.augment import colour_augment_batch
from vint_adapt.data.transforms import distinct_frames, normalize_frames
from vint_adapt.registry import get_task
from vint_adapt.training.datamodule import (EpochShuffleSampler, FixedOrderSampler, ViNTDataModule, collate,
                                            trajectory_offsets, window_groups)
from vint_adapt.training.loss import compute_losses

pytestmark = pytest.mark.usefixtures("no_mha_fastpath")
H, W = 64, 85


def dataset(**kwargs) -> ViNTDataset:
    trajs = [_coded_trajectory(0, 40), _coded_trajectory(1, 30), _coded_trajectory(2, 25)]
    return ViNTDataset(trajs, get_task("image")(), SamplingConfig(context_size=5, len_traj_pred=5), seed=3,
                       frame_offsets=trajectory_offsets(trajs), **kwargs)


def test_window_groups_are_runs_of_consecutive_windows_covering_every_sample():
    data = dataset()
    groups = window_groups(data, 4)
    assert sorted(i for g in groups for i in g) == list(range(len(data)))
    for group in groups:
        assert 1 <= len(group) <= 4
        samples = [data.samples[i] for i in group]
        assert len({s.traj_index for s in samples}) == 1
        assert group == list(range(group[0], group[0] + len(group)))
        assert [s.curr_time for s in samples] == list(range(samples[0].curr_time, samples[0].curr_time + len(group)))
    assert sum(len(g) < 4 for g in groups) <= 3  # only each trajectory's tail is shorter


def test_grouped_sampler_shuffles_runs_deterministically_and_validation_order_is_fixed():
    data = dataset()
    sampler = EpochShuffleSampler(data, seed=5, window_group=4)
    order = list(sampler)
    assert sorted(order) == list(range(len(data))) and order == list(sampler)
    runs = [order[k:k + 4] for k in range(0, len(order), 4)]
    full = sum(len(g) == 4 for g in window_groups(data, 4))
    assert all(r == list(range(r[0], r[0] + 4)) for r in runs[:full])  # whole runs first, so batches keep them
    sampler.set_epoch(1)
    assert list(sampler) != order and data.epoch == 1
    assert list(EpochShuffleSampler(data, seed=5)) != order  # window_group 1: today's shuffle of single windows
    fixed = FixedOrderSampler(data, seed=5, window_group=4)
    first = list(fixed)
    fixed.set_epoch(3)
    assert list(fixed) == first
    with pytest.raises(ValueError, match="data.window_group"):
        EpochShuffleSampler(data, seed=5, window_group=0)


def test_distinct_frames_encode_each_frame_once_and_recover_every_context():
    data = dataset()
    batch = collate([data.item(i, 0) for i in range(8)])  # 8 consecutive windows of trajectory 0
    frames, index = distinct_frames(batch["obs"], batch["obs_index"])
    assert frames.shape[0] == 8 + 5  # 13 distinct frames instead of 48
    rebuilt = frames[index].reshape(batch["obs"].shape)
    assert torch.equal(rebuilt, batch["obs"])


def _real_batch(seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    pool = torch.randint(0, 256, (20, 3, H, W), dtype=torch.uint8, generator=g)
    keys = torch.stack([torch.arange(2) + k for k in range(4)] + [torch.arange(2) + 10 + k for k in range(2)])
    return {"obs": pool[keys].reshape(6, 6, H, W), "obs_index": keys,
            "goal": torch.randint(0, 256, (6, 3, H, W), dtype=torch.uint8, generator=g)}


def test_shared_frame_path_has_the_same_outputs_loss_and_gradients_in_eval_mode():
    torch.manual_seed(0)
    model = ViNT(context_size=1, len_traj_pred=3, mha_num_attention_layers=1).eval()
    batch = _real_batch()
    labels = {"dist_label": torch.arange(6.0), "actions": torch.randn(6, 3, 4), "action_mask": torch.ones(6)}

    def loss_and_grads(shared: bool):
        model.zero_grad()
        goal = normalize_frames(batch["goal"])
        if shared:
            frames, index = distinct_frames(batch["obs"], batch["obs_index"])
            dist, actions = model.forward_shared_frames(normalize_frames(frames), index, goal)
        else:
            dist, actions = model(normalize_frames(batch["obs"]), goal)
        loss = compute_losses(dist, labels["dist_label"], actions, labels["actions"], labels["action_mask"])
        loss["total_loss"].backward()
        return loss["total_loss"].detach(), {n: p.grad.clone() for n, p in model.named_parameters()
                                             if p.grad is not None}

    loss_a, grads_a = loss_and_grads(False)
    loss_b, grads_b = loss_and_grads(True)
    assert torch.allclose(loss_a, loss_b, rtol=1e-5)
    assert grads_a.keys() == grads_b.keys() and len(grads_a) > 100
    for name in grads_a:
        assert torch.allclose(grads_a[name], grads_b[name], rtol=1e-3, atol=1e-6), name


def test_grouped_colour_jitter_gives_a_trajectory_one_look():
    batch = _real_batch()
    groups = torch.tensor([0, 0, 0, 0, 1, 1])
    torch.manual_seed(2)
    out = colour_augment_batch(batch, 1.0, groups)
    frames, index = distinct_frames(out["obs"], batch["obs_index"])
    # a frame shared by two windows of one trajectory looks the same in both after augmentation
    assert torch.equal(frames[index].reshape(out["obs"].shape), out["obs"])
    assert not torch.equal(out["obs"], batch["obs"])


def test_datamodule_with_window_groups_gives_batches_of_runs_and_row_keys():
    trajs = [_coded_trajectory(0, 40), _coded_trajectory(1, 30)]
    module = ViNTDataModule(trajs, trajs[:1], get_task("image")(), SamplingConfig(context_size=5, len_traj_pred=5),
                            batch_size=8, seed=1, window_group=4)
    batch = next(iter(module.train_dataloader()))
    assert batch["obs_index"].shape == (8, 6) and batch["traj_index"].shape == (8,)
    frames, _ = distinct_frames(batch["obs"], batch["obs_index"])
    assert frames.shape[0] < 8 * 6 / 2  # two runs of four windows share most of their frames
    pixel = batch["obs"][:, ::3, 0, 0].numpy().astype(int)  # coded frames: 50 * trajectory + time
    keys = batch["obs_index"].numpy()
    assert np.array_equal(np.diff(keys, axis=1), np.ones((8, 5), int))
    assert np.array_equal(pixel % 50, (keys - np.where(keys >= 40, 40, 0)) % 50)
    val = next(iter(module.val_dataloader()[0]))
    assert "obs_index" in val
