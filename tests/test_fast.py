"""The fast encoder path (vint_adapt.model.fast) computes what the plain efficientnet_pytorch model does."""

from __future__ import annotations

import copy
import pickle

import pytest
import torch

from vint_adapt import ViNT
from vint_adapt.model.fast import (
    FastConv2dStaticSamePadding,
    _depthwise_index_map,
    _SmallMapDepthwise,
    is_optimized,
    optimize_for_speed,
)



# compare the same attention kernels in both models (the switch is restored afterwards)
pytestmark = pytest.mark.usefixtures("no_mha_fastpath")


def small_vint(**kwargs) -> ViNT:
    torch.manual_seed(0)
    return ViNT(context_size=1, mha_num_attention_layers=1, **kwargs)


def inputs(batch: int = 3, context: int = 1) -> tuple[torch.Tensor, torch.Tensor]:
    g = torch.Generator().manual_seed(1)
    return torch.randn(batch, 3 * (context + 1), 64, 85, generator=g), torch.randn(batch, 3, 64, 85, generator=g)


def assert_grads_close(a: torch.nn.Module, b: torch.nn.Module, rtol: float = 1e-4) -> None:
    grads_a = {n: p.grad for n, p in a.named_parameters() if p.grad is not None}
    grads_b = {n: p.grad for n, p in b.named_parameters() if p.grad is not None}
    assert grads_a.keys() == grads_b.keys() and len(grads_a) > 100
    for name, ga in grads_a.items():
        scale = ga.abs().max().item()
        # relative to the tensor's largest entry: near-zero BN-bias gradients are rounding noise on both sides
        torch.testing.assert_close(grads_b[name], ga, rtol=0, atol=rtol * scale + 1e-9, msg=name)


@pytest.mark.parametrize("channels_last", [True, False])
def test_state_dict_unchanged_and_eval_outputs_match(channels_last: bool) -> None:
    plain = small_vint().eval()
    fast = optimize_for_speed(copy.deepcopy(plain), channels_last=channels_last)
    assert is_optimized(fast) and not is_optimized(plain)
    sd_plain, sd_fast = plain.state_dict(), fast.state_dict()
    assert list(sd_plain) == list(sd_fast)
    for key in sd_plain:
        assert torch.equal(sd_plain[key], sd_fast[key]), key
    assert [n for n, _ in plain.named_parameters()] == [n for n, _ in fast.named_parameters()]
    obs, goal = inputs()
    with torch.no_grad():
        d0, a0 = plain(obs, goal)
        d1, a1 = fast(obs, goal)
    torch.testing.assert_close(d1, d0, rtol=0, atol=1e-5)
    torch.testing.assert_close(a1, a0, rtol=0, atol=1e-5)
    # a fast model's state_dict loads into a plain one and vice versa
    ViNT(context_size=1, mha_num_attention_layers=1).load_state_dict(sd_fast)
    fast.load_state_dict(sd_plain)


def test_training_outputs_and_gradients_match() -> None:
    plain = small_vint().train()
    fast = optimize_for_speed(copy.deepcopy(plain))
    obs, goal = inputs(batch=4)
    results = []
    for model in (plain, fast):
        torch.manual_seed(123)  # same dropout / drop-connect draws: the fast path consumes RNG identically
        dist, actions = model(obs, goal)
        (dist.square().mean() + actions.square().mean()).backward()
        results.append((dist.detach(), actions.detach()))
    torch.testing.assert_close(results[1][0], results[0][0], rtol=0, atol=1e-5)
    torch.testing.assert_close(results[1][1], results[0][1], rtol=0, atol=1e-5)
    assert_grads_close(plain, fast)
    # BN running statistics evolve the same way
    for (k, v0), v1 in zip(plain.state_dict().items(), fast.state_dict().values()):
        if "running" in k:
            torch.testing.assert_close(v1, v0, rtol=1e-5, atol=1e-6, msg=k)


def test_small_map_depthwise_matches_conv() -> None:
    torch.manual_seed(0)
    for (h, w, k, s, pad) in [(2, 2, 5, 1, (2, 2, 2, 2)), (4, 5, 5, 2, (1, 2, 1, 2)), (4, 5, 3, 1, (1, 1, 1, 1))]:
        x = torch.randn(3, 7, h, w, requires_grad=True)
        weight = torch.randn(7, 1, k, k, requires_grad=True)
        ref = torch.nn.functional.conv2d(torch.nn.functional.pad(x, pad), weight, None, s, 0, 1, 7)
        index, mask, oh, ow = _depthwise_index_map(h, w, k, s, pad, x.device)
        out = _SmallMapDepthwise.apply(x, weight.reshape(7, -1)[:, index] * mask, oh, ow)
        torch.testing.assert_close(out, ref, rtol=0, atol=1e-5)
        g = torch.randn_like(ref)
        gx0, gw0 = torch.autograd.grad(ref, (x, weight), g)
        gx1, gw1 = torch.autograd.grad(out, (x, weight), g)
        torch.testing.assert_close(gx1, gx0, rtol=0, atol=1e-5)
        torch.testing.assert_close(gw1, gw0, rtol=0, atol=1e-4)


def test_full_size_model_eval_matches_and_pickles() -> None:
    plain = ViNT().eval()
    fast = optimize_for_speed(copy.deepcopy(plain))
    obs, goal = inputs(batch=2, context=5)
    with torch.no_grad():
        d0, a0 = plain(obs, goal)
        d1, a1 = fast(obs, goal)
    torch.testing.assert_close(d1, d0, rtol=0, atol=1e-5)
    torch.testing.assert_close(a1, a0, rtol=0, atol=1e-5)
    restored = pickle.loads(pickle.dumps(fast))
    assert isinstance(restored.obs_encoder._conv_stem, FastConv2dStaticSamePadding)
    with torch.no_grad():
        torch.testing.assert_close(restored(obs, goal)[1], a1, rtol=0, atol=1e-6)


def test_optimize_is_idempotent_and_adapter_models_work() -> None:
    from vint_adapt.registry import get_adapter

    model = small_vint()
    model.set_goal_encoder(get_adapter("gps")(token_dim=512))
    optimize_for_speed(model)
    optimize_for_speed(model)  # second call is harmless
    model.eval()
    obs, _ = inputs()
    with torch.no_grad():
        dist, actions = model(obs, torch.randn(3, 2))
    assert dist.shape == (3, 1) and actions.shape == (3, 5, 4) and torch.isfinite(actions).all()


def test_bf16_autocast_runs_close() -> None:
    plain = small_vint().eval()
    fast = optimize_for_speed(copy.deepcopy(plain))
    obs, goal = inputs()
    with torch.no_grad():
        _, a0 = plain(obs, goal)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            _, a1 = fast(obs, goal)
    assert (a1.float() - a0).abs().max() < 0.1  # bf16 is an opt-in approximation, not float-exact


def test_bf16_autocast_keeps_depthwise_convs_fp32_and_trains() -> None:
    from vint_adapt.model.fast import FastConv2dStaticSamePadding

    fast = optimize_for_speed(small_vint()).train()
    dtypes: dict[str, set] = {"depthwise": set(), "pointwise": set()}

    def record(module, args, out):
        dtypes["depthwise" if module.groups > 1 else "pointwise"].add(out.dtype)

    for module in fast.obs_encoder.modules():
        if isinstance(module, FastConv2dStaticSamePadding) and (module.groups > 1 or module.kernel_size == (1, 1)):
            module.register_forward_hook(record)
    obs, goal = inputs()
    with torch.autocast("cpu", dtype=torch.bfloat16):
        dist, actions = fast(obs, goal)
    (dist.float().square().mean() + actions.float().square().mean()).backward()
    assert dtypes["depthwise"] == {torch.float32}
    assert dtypes["pointwise"] == {torch.bfloat16}  # the 1x1 convs do run in bf16
    grads = [p.grad for n, p in fast.obs_encoder.named_parameters() if not n.startswith("_fc.")]  # _fc: unused head
    assert all(g is not None and g.dtype == torch.float32 and torch.isfinite(g).all() for g in grads)


def test_fused_adamw_matches_the_per_parameter_update() -> None:
    from vint_adapt.training.module import make_adamw

    a, b = small_vint(), small_vint()
    obs, goal = inputs()
    for model in (a, b):
        torch.manual_seed(2)  # the same dropout masks
        dist, actions = model(obs, goal)
        (dist.square().mean() + actions.square().mean()).backward()
    fused = make_adamw([{"params": list(a.parameters()), "lr": 1e-3}], lr=1e-3, weight_decay=0.01)
    loop = torch.optim.AdamW(b.parameters(), lr=1e-3, weight_decay=0.01, foreach=False)
    assert fused.defaults["fused"] is True
    for _ in range(3):
        fused.step()
        loop.step()
    for (name, pa), pb in zip(a.named_parameters(), b.parameters()):
        torch.testing.assert_close(pa, pb, rtol=0, atol=1e-6, msg=name)
