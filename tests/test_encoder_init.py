"""Encoder initialisations (issue 20): SimCLR's views and loss, loading a local encoder file key by key into
ViNT's encoders, the ``task=simclr`` recipe and ``backbone.encoder_init`` through the CLI."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import torch

from tests.conftest import TINY, run_cli
from vint_adapt.checkpoint import CheckpointError, load_checkpoint
from vint_adapt.model.efficientnet import build_efficientnet, pooled_conv_features
from vint_adapt.model.encoder_init import check_encoder_init, init_encoders, read_encoder_state
from vint_adapt.model.vint import ViNT
from vint_adapt.training.simclr import nt_xent, random_views

SMALL = dict(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)
SOURCE = ["data.towns=[generated:0-1]"]


def _signal(net: torch.nn.Module) -> torch.nn.Module:
    """Give BatchNorm statistics that pass a signal through (default-initialised encoders flatten it)."""
    with torch.no_grad():
        for module in net.modules():
            if isinstance(module, torch.nn.BatchNorm2d):
                module.running_var.uniform_(0.05, 0.2)
                module.running_mean.uniform_(-0.2, 0.2)
    return net.eval()


def test_views_are_random_crops_in_range_and_reproducible() -> None:
    frames = torch.randint(0, 256, (6, 3, 64, 85), dtype=torch.uint8)
    torch.manual_seed(3)
    a = random_views(frames, crop_scale=0.5, flip=0.5, colour_jitter=0.6)
    torch.manual_seed(3)
    b = random_views(frames, crop_scale=0.5, flip=0.5, colour_jitter=0.6)
    assert a.shape == (6, 3, 64, 85) and a.dtype == torch.float32 and 0 <= a.min() and a.max() <= 1
    torch.testing.assert_close(a, b)
    assert (random_views(frames, 0.5, 0.5, 0.6) - a).abs().mean() > 0.01  # another draw, other views
    # a flip alone (whole frame, no colour change) mirrors the frame exactly
    flat = torch.arange(85, dtype=torch.uint8).expand(1, 3, 64, 85).contiguous()
    torch.manual_seed(0)
    mirrored = random_views(flat, crop_scale=1.0, flip=1.0, colour_jitter=0.0)
    column = mirrored[0, 0, 32]  # the aspect draw can crop a little; the ramp must run backwards
    assert column[0] > column[-1] and torch.all(column[1:] <= column[:-1] + 1e-6)


def test_nt_xent_rewards_finding_the_twin() -> None:
    torch.manual_seed(0)
    z = torch.randn(8, 16)
    matched, accuracy = nt_xent(z, z + 0.01 * torch.randn(8, 16), temperature=0.1)
    assert accuracy == 1.0 and matched < 0.1
    unrelated, _ = nt_xent(torch.randn(256, 16), torch.randn(256, 16), temperature=1e3)
    assert unrelated == pytest.approx(math.log(2 * 256 - 1), rel=1e-3)  # uniform over the other 511 views


def test_encoder_file_initialises_both_encoders(tmp_path: Path) -> None:
    torch.manual_seed(0)
    source = _signal(build_efficientnet("efficientnet-b0", in_channels=3))
    bare = tmp_path / "imagenet_like.pth"
    torch.save({f"module.{k}": v for k, v in source.state_dict().items() if not k.startswith("_fc.")}, bare)
    assert set(read_encoder_state(bare)) == {k for k in source.state_dict() if not k.startswith("_fc.")}
    model = ViNT(**SMALL).eval()
    assert init_encoders(model, bare) == ["obs_encoder", "goal_encoder"]
    for key, value in source.state_dict().items():
        if not key.startswith("_fc."):
            torch.testing.assert_close(model.obs_encoder.state_dict()[key], value)
    # the goal encoder's 6-channel stem sees (current frame, goal): two equal images give the encoder's response
    x = torch.randn(2, 3, 64, 85)
    with torch.no_grad():
        expected = pooled_conv_features(source, x)
        torch.testing.assert_close(pooled_conv_features(model.obs_encoder, x), expected)
        fused = pooled_conv_features(model.goal_encoder, torch.cat([x, x], 1))
    assert expected.std() > 1e-3 and float((fused - expected).norm() / expected.norm()) < 1e-3  # float rounding


def test_encoder_file_of_another_network_is_refused_by_name(tmp_path: Path) -> None:
    wrong = tmp_path / "b1.pth"
    torch.save(build_efficientnet("efficientnet-b1", in_channels=3).state_dict(), wrong)
    with pytest.raises(CheckpointError, match="b1.pth.*(missing|unexpected|mismatch)"):
        init_encoders(ViNT(**SMALL), wrong)
    partial = tmp_path / "partial.pth"
    state = build_efficientnet("efficientnet-b0", in_channels=3).state_dict()
    torch.save({k: v for k, v in state.items() if "_blocks.3." not in k}, partial)
    with pytest.raises(CheckpointError, match=r"missing key\(s\) \['_blocks\.3\."):
        init_encoders(ViNT(**SMALL), partial)
    for bad in ("imagenet", "file:", "scratch "):
        with pytest.raises(ValueError, match="backbone.encoder_init must be"):
            check_encoder_init(bad)


def test_simclr_recipe_trains_an_encoder_that_scratch_runs_start_from(workspace: Path, tmp_path: Path) -> None:
    cache = f"paths.cache_dir={workspace / '.cache'}"
    run = tmp_path / "simclr"
    run_cli("task=simclr", *TINY, *SOURCE, "trainer.val_check_interval=2", f"hydra.run.dir={run}", cache,
            cwd=workspace)
    payload = load_checkpoint(run / "encoder.pt")
    assert payload["kind"] == "encoder" and payload["encoder"] == "efficientnet-b0"
    metrics = (run / "csv" / "metrics.csv").read_text()
    assert "train/total_loss" in metrics and "val_total_loss" in metrics and "val/twin_accuracy" in metrics
    initial = build_efficientnet("efficientnet-b0", in_channels=3).state_dict()
    stem = payload["state_dict"]["_conv_stem.weight"]
    assert stem.shape == initial["_conv_stem.weight"].shape

    scratch = tmp_path / "from_simclr"
    run_cli("task=encoder_file_init", *TINY, "task.family='SimCLR (file)'", f"backbone.encoder_init=file:{run / 'encoder.pt'}",
            "trainer.limit_train_batches=1", "optim.lr=0", f"hydra.run.dir={scratch}", cache, cwd=workspace)
    trained = load_checkpoint(scratch / "model.pt")["state_dict"]
    # lr 0: the model's encoders are exactly the file's (running BN statistics may move; weights may not)
    torch.testing.assert_close(trained["obs_encoder._conv_stem.weight"], stem)
    torch.testing.assert_close(trained["goal_encoder._conv_stem.weight"], torch.cat([stem, stem], 1) / 2)
    import json

    record = json.loads((scratch / "record.json").read_text())
    assert record["config.task.family"] == "SimCLR (file)" and record["config.backbone.encoder_init"].startswith("file:")

    # encoder_init=simclr with nothing cached and no on-demand run: the message names the command
    missing = run_cli("task=simclr_init", *TINY, "task.auto_pretrain=false", f"hydra.run.dir={tmp_path / 'x'}",
                      f"paths.cache_dir={tmp_path / 'empty_cache'}", cwd=workspace, check=False)
    assert missing.returncode != 0 and "needs a SimCLR encoder" in missing.stderr and "task=simclr" in missing.stderr
    # encoders of a run that loads a whole pretrained backbone cannot start elsewhere
    clash = run_cli("task=gps_adapt", *TINY, "backbone.encoder_init=simclr", f"hydra.run.dir={tmp_path / 'y'}",
                    cache, cwd=workspace, check=False)
    assert clash.returncode != 0 and "task.init=scratch" in clash.stderr
