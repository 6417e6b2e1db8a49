"""optim.match_goal_token: a fresh goal adapter's tokens scaled to the observation tokens' norm, its goal
distinctions kept; applied through the CLI only where the adapter is new on a pretrained backbone."""

from __future__ import annotations

import torch

from tests.conftest import TINY, run_cli
from vint_adapt.model.goal_token import goal_output_layer, match_goal_token_scale, token_norms
from vint_adapt.model.vint import ViNT
from vint_adapt.training.build import build_goal_encoder


def _model() -> ViNT:
    torch.manual_seed(0)
    model = ViNT(context_size=1, len_traj_pred=3, mha_num_attention_layers=1)
    model.set_goal_encoder(build_goal_encoder("gps", {}, model))
    with torch.no_grad():  # observation tokens far larger than a fresh adapter's, as in a pretrained backbone
        model.compress_obs_enc.bias.fill_(5.0)
    return model.eval()


def _batches() -> list[tuple[torch.Tensor, torch.Tensor]]:
    torch.manual_seed(1)
    return [(torch.randn(4, 6, 64, 85), torch.randn(4, 2)) for _ in range(2)]


def test_goal_tokens_take_the_observation_tokens_norm_and_keep_their_differences() -> None:
    model, batches = _model(), _batches()
    forward = lambda b: model(*b)  # noqa: E731
    obs_norm, goal_norm = token_norms(model, batches, forward)
    assert obs_norm > 20 * goal_norm  # the mismatch being fixed
    assert goal_output_layer(model) is model.goal_encoder.mlp[2]  # the GPS MLP's last Linear (compression: Identity)
    goal = batches[0][1]
    with torch.no_grad():
        before = model.goal_token(None, goal)
    gain, was, now = match_goal_token_scale(model, batches, forward)
    assert abs(was - goal_norm) < 1e-6 * goal_norm and abs(gain - obs_norm / goal_norm) < 1e-6 * gain
    assert abs(now - obs_norm) < 1e-3 * obs_norm  # measured again after scaling
    with torch.no_grad():
        torch.testing.assert_close(model.goal_token(None, goal), gain * before)  # one gain: the same token directions


def test_cli_scales_a_new_adapter_on_a_backbone_only(workspace, tiny_backbone) -> None:
    fresh = workspace / "gps_match"
    run_cli("task=gps_frozen", *TINY, f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}",
            f"hydra.run.dir={fresh}", cwd=workspace)
    assert "goal tokens scaled x" in (fresh / "__main__.log").read_text()
    off = workspace / "gps_match_off"
    run_cli("task=gps_frozen", *TINY, f"backbone.checkpoint={tiny_backbone}", "optim.match_goal_token=false",
            f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={off}", cwd=workspace)
    assert "goal tokens scaled" not in (off / "__main__.log").read_text()
    scratch = workspace / "gps_match_scratch"  # nothing pretrained to match
    run_cli("task=scratch", "task.goal=position", "adapter.name=gps", *TINY, f"paths.cache_dir={workspace / '.cache'}",
            f"hydra.run.dir={scratch}", cwd=workspace)
    assert "goal tokens scaled" not in (scratch / "__main__.log").read_text()
