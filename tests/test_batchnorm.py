"""Precise BatchNorm statistics after training: exact averages, frozen BNs untouched, wired into real fits."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from torch import nn

from vint_adapt.training.batchnorm import recalibrate_batchnorm, trainable_batchnorms


def _net() -> nn.Sequential:
    torch.manual_seed(0)
    return nn.Sequential(nn.Conv2d(3, 4, 3), nn.BatchNorm2d(4, momentum=0.01), nn.ReLU(), nn.Dropout(0.5),
                         nn.Conv2d(4, 2, 1), nn.BatchNorm2d(2, momentum=0.01))


def test_statistics_become_the_exact_average_over_the_batches():
    net = _net()
    batches = [torch.randn(8, 3, 10, 10) * 3 + 1 for _ in range(5)]
    used = recalibrate_batchnorm(net, batches, net)
    assert used == 5
    conv_out = [net[0](b) for b in batches]
    mean = torch.stack([c.mean(dim=(0, 2, 3)) for c in conv_out]).mean(0)
    var = torch.stack([c.var(dim=(0, 2, 3), unbiased=True) for c in conv_out]).mean(0)
    torch.testing.assert_close(net[1].running_mean, mean, rtol=1e-4, atol=1e-5)
    torch.testing.assert_close(net[1].running_var, var, rtol=1e-4, atol=1e-5)
    assert int(net[1].num_batches_tracked) == 5
    assert net[1].momentum == 0.01 and net.training  # momentum and modes restored
    # after recalibration, eval mode normalises the calibration data to ~zero mean / unit variance
    with torch.no_grad():
        net.eval()
        out = net[1](torch.cat(conv_out))
    assert out.mean(dim=(0, 2, 3)).abs().max() < 0.05
    assert (out.var(dim=(0, 2, 3)) - 1).abs().max() < 0.1


def test_frozen_batchnorms_keep_their_statistics_and_dropout_is_off():
    net = _net()
    net[1].requires_grad_(False)
    net[1].running_mean.fill_(7.0)
    assert trainable_batchnorms(net) == [net[5]]
    seen = []
    net[3].register_forward_hook(lambda m, i, o: seen.append(m.training))
    recalibrate_batchnorm(net, [torch.randn(4, 3, 8, 8)], net)
    assert torch.all(net[1].running_mean == 7.0)
    assert seen == [False]


def test_no_batches_is_refused_before_anything_is_reset():
    net = _net()
    net[1].running_mean.fill_(3.0)
    with pytest.raises(ValueError, match="no batches"):
        recalibrate_batchnorm(net, iter([]), net)
    assert torch.all(net[1].running_mean == 3.0)


def test_trained_models_see_frames_in_eval_mode(workspace: Path, tiny_backbone: Path):
    """A real ``task=pretrain`` fit (2 steps) ends with BN statistics refilled from calibration batches, so
    the eval-mode encoder still tells frames apart; with the statistics a short momentum-0.01 run leaves
    (about the initial ones) every frame maps to the same features."""
    import numpy as np

    from vint_adapt.data.format import load_dataset
    from vint_adapt.data.transforms import normalize_frames
    from vint_adapt.model.efficientnet import pooled_features
    from vint_adapt.training.build import load_model

    model = load_model(tiny_backbone)
    tracked = {int(m.num_batches_tracked) for m in model.modules() if isinstance(m, nn.BatchNorm2d)}
    assert len(tracked) == 1 and tracked.pop() > 2  # the calibration batches, not the 2 training steps
    root = next((workspace / ".cache" / "datasets").glob("generated_0_*"))
    frames = load_dataset(root, split="train")[0].frames[:32]
    x = normalize_frames(torch.from_numpy(np.array(frames)).permute(0, 3, 1, 2))
    encoder = model.obs_encoder.eval()
    with torch.no_grad():
        calibrated = pooled_features(encoder, x).std(dim=0).mean().item()
        for bn in encoder.modules():
            if isinstance(bn, nn.BatchNorm2d):
                bn.reset_running_stats()
        initial = pooled_features(encoder, x).std(dim=0).mean().item()
    assert calibrated > 0.02
    assert initial < 1e-3 * calibrated


def test_adabn_gives_a_frozen_encoder_the_run_s_statistics(workspace: Path, tiny_backbone: Path):
    """optim.recalibrate_frozen_bn=true on a frozen backbone: the observation encoder's BN statistics come from the
    run's frames (its weights stay the backbone's), model.pt and trained_parts.pt both carry them; without a
    frozen encoder the setting is refused by name."""
    from tests.conftest import TINY, run_cli
    from vint_adapt.training.build import load_model

    run_dir = workspace / "gps_frozen_adabn"
    run_cli("task=gps_frozen", *TINY, f"backbone.checkpoint={tiny_backbone}", "optim.recalibrate_frozen_bn=true",
            f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={run_dir}", cwd=workspace)
    assert "BN statistics from" in (run_dir / "__main__.log").read_text()
    base, tuned = load_model(tiny_backbone), load_model(run_dir / "model.pt")
    base_state, tuned_state = base.obs_encoder.state_dict(), tuned.obs_encoder.state_dict()
    stats = [k for k in base_state if k.endswith(("running_mean", "running_var"))]
    weights = [k for k in base_state if k.endswith(("weight", "bias"))]
    assert all(torch.equal(base_state[k], tuned_state[k]) for k in weights)
    assert sum(not torch.allclose(base_state[k], tuned_state[k]) for k in stats) > len(stats) // 2
    rebuilt = load_model(run_dir / "trained_parts.pt").obs_encoder.state_dict()
    assert all(torch.equal(rebuilt[k], tuned_state[k]) for k in stats)
    bad = run_cli("task=gps_adapt", *TINY, f"backbone.checkpoint={tiny_backbone}", "optim.recalibrate_frozen_bn=true",
                  f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={workspace / 'adabn_bad'}",
                  cwd=workspace, check=False)
    assert bad.returncode != 0 and "optim.recalibrate_frozen_bn" in bad.stdout + bad.stderr
