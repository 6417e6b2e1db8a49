"""GNM (issue 20): the model's shapes and outputs, its goal pathway replaced by an adapter, and
``backbone.arch=gnm`` through the CLI (pretrain, adapt, evaluate; a ViNT run refuses its file by name)."""

from __future__ import annotations

import torch

from vint_adapt.model.gnm import GNM
from vint_adapt.model.mobilenet import MobileNetV2Features
from vint_adapt.model.vint import ViNT
from vint_adapt.training.build import build_goal_encoder


def _parameters(model: torch.nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())


def test_mobilenet_features_take_stacked_frames() -> None:
    net = MobileNetV2Features(num_images=6).eval()
    assert net(torch.randn(2, 18, 64, 85)).shape == (2, 1280, 2, 3)  # stride 32
    assert 2.0e6 < _parameters(net) < 2.5e6  # MobileNetV2's 2.2M feature parameters (+ the wider stem)


def test_gnm_predicts_vint_s_outputs_from_its_goal() -> None:
    torch.manual_seed(0)
    model = GNM(context_size=5, len_traj_pred=5)  # training-mode BatchNorm: untrained running stats flatten the signal
    assert model.config_dict()["arch"] == "gnm"
    assert _parameters(model) < _parameters(ViNT()) / 3  # the lower-capacity model of the comparison
    obs, goal = torch.randn(3, 18, 64, 85), torch.randn(3, 3, 64, 85)
    with torch.no_grad():
        dist, actions = model(obs, goal)
        other, _ = model(obs, torch.randn(3, 3, 64, 85))
    assert dist.shape == (3, 1) and actions.shape == (3, 5, 4)
    torch.testing.assert_close(actions[..., 2:].norm(dim=-1), torch.ones(3, 5))  # unit (cos, sin)
    assert (dist - other).abs().max() > 1e-6 and dist.std() > 1e-6  # the goal image and the frames reach the heads


def test_gnm_goal_pathway_is_replaced_by_a_registered_adapter() -> None:
    torch.manual_seed(0)
    model = GNM(context_size=2, len_traj_pred=3, learn_angle=False)
    gps = build_goal_encoder("gps", {}, ViNT(context_size=2, len_traj_pred=3).config)
    model.set_goal_encoder(gps)
    assert model.compress_goal_enc[0].in_features == gps.feature_dim
    obs = torch.randn(4, 9, 64, 85)
    dist, actions = model(obs, torch.randn(4, 2))
    assert dist.shape == (4, 1) and actions.shape == (4, 3, 2)
    (dist.sum() + actions.sum()).backward()
    assert model.goal_encoder.latent.grad is not None  # the adapter trains through the GNM heads
    assert all(p.grad is not None for p in model.compress_goal_enc.parameters())


def test_gnm_by_config_pretrains_adapts_and_drives(workspace, tmp_path) -> None:
    """``backbone.arch=gnm`` through the CLI: the pretrain recipe, the frozen-backbone GPS adapter on it, and a
    closed-loop evaluation (the plain forward: GNM has no per-frame encoder to step)."""
    import json

    from tests.conftest import TINY, run_cli
    from vint_adapt.checkpoint import load_checkpoint

    cache = f"paths.cache_dir={workspace / '.cache'}"
    arch = ["backbone.arch=gnm", "backbone.obs_encoding_size=64"]
    pre = tmp_path / "pretrain_gnm"
    run_cli("task=pretrain_gnm", *TINY, *arch, "data.towns=[generated:0-1]", f"hydra.run.dir={pre}", cache,
            cwd=workspace)
    payload = load_checkpoint(pre / "model.pt")
    assert payload["model_config"] == {"arch": "gnm", "context_size": 1, "len_traj_pred": 3, "learn_angle": True,
                                       "obs_encoding_size": 64}
    assert any(k.startswith("goal_encoder.net.features.") for k in payload["state_dict"])

    adapted = tmp_path / "gps"
    run_cli("task=gps_frozen", *TINY, *arch, f"backbone.checkpoint={pre / 'model.pt'}", "task.family=GNM",
            "task.evaluate_after=true", "eval.episodes=1", "eval.max_steps=4", "eval.pictures=false",
            f"hydra.run.dir={adapted}", cache, cwd=workspace)
    summary = json.loads((adapted / "summary.json").read_text())
    assert summary["adapter"] == "gps" and summary["trainable_params"] < summary["total_params"] / 2
    trained = load_checkpoint(adapted / "model.pt")["state_dict"]
    frozen = payload["state_dict"]
    torch.testing.assert_close(trained["obs_encoder.features.0.0.weight"], frozen["obs_encoder.features.0.0.weight"])
    assert summary["evaluation"]["episodes"] == 1
    mismatch = run_cli("task=gps_frozen", *TINY, f"backbone.checkpoint={pre / 'model.pt'}",
                       f"hydra.run.dir={tmp_path / 'vint_on_gnm'}", cache, cwd=workspace, check=False)
    assert mismatch.returncode != 0 and "another architecture" in mismatch.stderr
    assert "backbone.arch=gnm" in mismatch.stderr and "backbone.obs_encoding_size=64" in mismatch.stderr
