"""The ViNT backbone matches the official implementation: manifest, forward anchors, goal-encoder swap."""

from __future__ import annotations

import json
import math

import pytest
import torch

from vint_adapt import ViNT
from tests.anchors import ANCHORS, fill_by_anchor_recipe

MANIFEST = json.loads((ANCHORS / "vint_state_dict.json").read_text())
FORWARD = json.loads((ANCHORS / "vint_forward_anchor.json").read_text())


@pytest.fixture(scope="module")
def anchored_model() -> tuple[ViNT, dict]:
    model = ViNT()
    inputs = fill_by_anchor_recipe(model, FORWARD)
    return model, inputs


def test_state_dict_matches_official_manifest() -> None:
    model = ViNT(**MANIFEST["constructor_kwargs"])
    ours = [(key, list(value.shape)) for key, value in model.state_dict().items()]
    assert ours == [(key, shape) for key, shape in MANIFEST["state_dict"].items()]
    assert len(ours) == MANIFEST["state_dict_num_keys"] == 799
    assert sum(p.numel() for p in model.parameters()) == MANIFEST["param_counts"]["total"]
    assert sum(v.numel() for v in model.state_dict().values()) == MANIFEST["state_dict_total_numel"]
    for group, count in MANIFEST["param_counts"]["per_top_level_submodule"].items():
        assert sum(p.numel() for p in getattr(model, group).parameters()) == count, group


def test_decoder_anchor(anchored_model) -> None:
    model, inputs = anchored_model
    anchor = FORWARD["decoder_anchor"]
    with torch.no_grad():
        final_repr = model.decoder(inputs["tokens"])
        dist, actions = model.decode(inputs["tokens"])
    torch.testing.assert_close(final_repr, torch.tensor(anchor["final_repr"]), rtol=0, atol=1e-4)
    torch.testing.assert_close(dist, torch.tensor(anchor["dist_pred"]), rtol=0, atol=1e-4)
    torch.testing.assert_close(actions, torch.tensor(anchor["action_pred"]), rtol=0, atol=1e-4)


def test_full_model_anchor(anchored_model) -> None:
    model, inputs = anchored_model
    anchor = FORWARD["full_model_anchor"]
    with torch.no_grad():
        dist, actions = model(inputs["obs"], inputs["goal"])
    assert dist.shape == (2, 1) and actions.shape == (2, 5, 4)
    torch.testing.assert_close(dist, torch.tensor(anchor["dist_pred"]), rtol=1e-3, atol=1e-4)
    torch.testing.assert_close(actions, torch.tensor(anchor["action_pred"]), rtol=1e-3, atol=1e-4)
    # the anchor is sensitive to frame order: reversing the context must change the output
    reversed_obs = torch.cat(list(reversed(torch.split(inputs["obs"], 3, dim=1))), dim=1)
    with torch.no_grad():
        _, flipped = model(reversed_obs, inputs["goal"])
    assert (flipped - actions).abs().max() > 1e-3


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(context_size=3, len_traj_pred=8, mha_num_attention_heads=2, mha_num_attention_layers=2),
        dict(context_size=1, len_traj_pred=3, learn_angle=False, obs_encoding_size=256, late_fusion=True),
    ],
)
def test_other_sizes(kwargs) -> None:
    model = ViNT(**kwargs).eval()
    context, horizon = kwargs["context_size"], kwargs["len_traj_pred"]
    obs = torch.randn(2, 3 * (context + 1), 64, 85)
    with torch.no_grad():
        dist, actions = model(obs, torch.randn(2, 3, 64, 85))
    assert dist.shape == (2, 1)
    assert actions.shape == (2, horizon, 4 if kwargs.get("learn_angle", True) else 2)
    assert model.decoder.positional_encoding.pos_enc.shape == (1, context + 2, kwargs.get("obs_encoding_size", 512))
    if kwargs.get("learn_angle", True):
        torch.testing.assert_close(actions[..., 2:].norm(dim=-1), torch.ones(2, horizon))


def test_sa_layer_never_gets_gradients() -> None:
    model = ViNT(context_size=1, mha_num_attention_layers=1)
    dist, actions = model(torch.randn(2, 6, 64, 85), torch.randn(2, 3, 64, 85))
    (dist.sum() + actions.sum()).backward()
    sa_params = list(model.decoder.sa_layer.parameters())
    assert sa_params and all(not p.requires_grad and p.grad is None for p in sa_params)
    assert model.decoder.sa_decoder.layers[0].linear1.weight.grad is not None
    # the template is not shared with the running layers
    assert model.decoder.sa_layer.linear1.weight.data_ptr() != model.decoder.sa_decoder.layers[0].linear1.weight.data_ptr()


class _HeadingGoal(torch.nn.Module):
    """A minimal goal encoder: a heading angle -> 64 features."""

    feature_dim = 64

    def __init__(self) -> None:
        super().__init__()
        self.net = torch.nn.Linear(2, 64)

    def forward(self, obs_current: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        return self.net(torch.stack([goal.cos(), goal.sin()], dim=-1))


def test_goal_encoder_is_replaceable_without_subclassing() -> None:
    model = ViNT(context_size=1, mha_num_attention_layers=1)
    before = {k: v.clone() for k, v in model.named_parameters() if not k.startswith(("goal_encoder", "compress_goal"))}
    model.set_goal_encoder(_HeadingGoal())
    assert isinstance(model.compress_goal_enc, torch.nn.Linear) and model.compress_goal_enc.in_features == 64
    assert not any(k.startswith("goal_encoder._conv_stem") for k in model.state_dict())
    dist, actions = model(torch.randn(3, 6, 64, 85), torch.tensor([0.0, math.pi / 2, -1.0]))
    assert dist.shape == (3, 1) and actions.shape == (3, 5, 4)
    actions.sum().backward()
    assert model.goal_encoder.net.weight.grad.abs().sum() > 0
    after = dict(model.named_parameters())
    assert all(torch.equal(before[k], after[k]) for k in before)
