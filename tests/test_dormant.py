"""Dormant decoder units (optim.revive_dormant): scored on data, revived with the model's outputs unchanged, and
trainable again; a frozen decoder is left alone; the CLI revives on a fresh fit only."""

from __future__ import annotations

import torch

from tests.conftest import TINY, run_cli
from vint_adapt.model.dormant import dormancy_scores, relu_chain, revive_dormant_units
from vint_adapt.model.gnm import GNM
from vint_adapt.model.vint import ViNT


def _kill_units(model: ViNT, layer: int, units: list[int]) -> None:
    """Make ``units`` of decoder layer ``layer`` dead: a large negative bias keeps their ReLU at zero."""
    with torch.no_grad():
        model.decoder.output_layers[layer].bias[units] = -1e4


def _data() -> list[tuple[torch.Tensor, torch.Tensor]]:
    torch.manual_seed(1)
    return [(torch.randn(4, 6, 64, 85), torch.randn(4, 3, 64, 85)) for _ in range(2)]


def test_killed_units_score_zero_and_revive_without_changing_outputs() -> None:
    torch.manual_seed(0)
    model = ViNT(context_size=1, len_traj_pred=3, mha_num_attention_layers=1).eval()
    _kill_units(model, 2, [0, 5, 7])
    batches = _data()
    forward = lambda b: model(*b)  # noqa: E731
    scores = dormancy_scores(model, batches, forward)
    assert [len(s) for s in scores] == [512, 256, 128, 64, 32]
    assert (scores[2][[0, 5, 7]] == 0).all()
    assert abs(scores[0].mean().item() - 1.0) < 1e-5  # relative to the layer's mean
    with torch.no_grad():
        before = [model(*b) for b in batches]
    revived = revive_dormant_units(model, scores, tau=0.0, generator=torch.Generator().manual_seed(0))
    assert revived[2] >= 3  # at least the killed ones (a random init has some dead units of its own)
    after_scores = dormancy_scores(model, batches, forward)
    assert (after_scores[2][[0, 5, 7]] > 0).any()  # fresh incoming weights: they fire again
    assert model.decoder.output_layers[3].weight[:, [0, 5, 7]].abs().max() == 0  # zero outgoing weights ...
    with torch.no_grad():
        for (dist0, act0), b in zip(before, batches):
            dist1, act1 = model(*b)
            torch.testing.assert_close(dist1, dist0)  # ... so the outputs are exactly as before
            torch.testing.assert_close(act1, act0)


def test_revived_units_get_gradient_where_dead_ones_got_none() -> None:
    torch.manual_seed(0)
    model = ViNT(context_size=1, len_traj_pred=3, mha_num_attention_layers=1).eval()
    _kill_units(model, 4, [1, 2])
    obs, goal = _data()[0]

    def incoming_gradient() -> torch.Tensor:
        model.zero_grad()
        dist, actions = model(obs, goal)
        (dist.square().mean() + actions.square().mean()).backward()
        return model.decoder.output_layers[4].weight.grad[[1, 2]].abs().sum()

    assert incoming_gradient() == 0  # a dead ReLU never comes back by itself
    revive_dormant_units(model, dormancy_scores(model, [(obs, goal)], lambda b: model(*b)), tau=0.0)
    assert incoming_gradient() == 0  # outgoing weights start at zero ...
    model.zero_grad()
    dist, actions = model(obs, goal)
    (dist.square().mean() + actions.square().mean()).backward()
    assert model.dist_predictor[0].weight.grad[:, [1, 2]].abs().sum() > 0  # ... and get gradient at once


def test_frozen_layers_are_left_alone_and_gnm_declares_its_mlp() -> None:
    torch.manual_seed(0)
    model = ViNT(context_size=1, len_traj_pred=3, mha_num_attention_layers=1).eval()
    _kill_units(model, 1, [3])
    model.decoder.requires_grad_(False)
    weights = model.decoder.output_layers[1].weight.clone()
    scores = dormancy_scores(model, _data(), lambda b: model(*b))
    assert revive_dormant_units(model, scores, tau=0.0)[:4] == [0, 0, 0, 0]
    torch.testing.assert_close(model.decoder.output_layers[1].weight, weights)
    gnm = GNM(context_size=1, len_traj_pred=3)
    assert [layer.out_features for layer, _ in relu_chain(gnm)] == [256, 32]
    assert [reader.out_features for reader in relu_chain(gnm)[-1][1]] == [1, 12]


def test_cli_revives_on_a_fresh_fit(tmp_path, tiny_backbone) -> None:
    proc = run_cli("task=gps_adapt", *TINY, f"backbone.checkpoint={tiny_backbone}", "optim.revive_dormant=0.0",
                   f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    log = (tmp_path / "run" / "__main__.log").read_text()
    assert "step 0: revived dormant decoder units (optim.revive_dormant=0.0)" in log, proc.stdout[-2000:]
    assert "of [512, 256, 128, 64, 32] per layer" in log
    bad = run_cli("task=gps_adapt", *TINY, "optim.revive_dormant=-1", f"hydra.run.dir={tmp_path / 'bad'}",
                  cwd=tmp_path, check=False)
    assert bad.returncode != 0 and "optim.revive_dormant" in bad.stderr + bad.stdout
