"""LoRA fine-tuning (issue 8): targets, eval-mode effect, out_proj, sa_layer, conv LoRA, save / load / merge."""

from __future__ import annotations

import copy
import functools
import logging
import math
import re

import pytest
import torch
from efficientnet_pytorch.utils import Conv2dStaticSamePadding
from peft.tuners.tuners_utils import BaseTunerLayer
from torch import nn

from vint_adapt import ViNT
from vint_adapt.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from vint_adapt.model.fast import FastConv2dStaticSamePadding, optimize_for_speed
from vint_adapt.lora import (
    DEFAULT_TARGETS,
    LoraSettings,
    apply_lora,
    base_state_dict,
    file_sha256,
    load_lora,
    merge_lora,
    resolve_targets,
    save_lora,
    trainable_parameters,
)

RANK = 4


GAIN_CONV = 1.7  # the forward anchor's recipe gain for the EfficientNet weights


@functools.lru_cache(maxsize=1)
def _filled_state_dict() -> dict[str, torch.Tensor]:
    """The forward anchor's fill recipe, with a seeded generator instead of its (slow) float64 hash."""
    gen = torch.Generator().manual_seed(0)
    model = ViNT(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)
    state = {}
    for key, tensor in model.state_dict().items():
        u = torch.rand(tensor.shape, generator=gen) * 2 - 1 if tensor.is_floating_point() else tensor
        if key.endswith(("num_batches_tracked", "pos_enc")):
            value = tensor
        elif key.endswith("running_var"):
            value = torch.ones_like(tensor)
        elif key.endswith("running_mean"):
            value = torch.zeros_like(tensor)
        elif tensor.dim() >= 2:
            gain = GAIN_CONV if key.startswith(("obs_encoder", "goal_encoder")) else 1.0
            value = u * gain * math.sqrt(3.0 / (tensor.numel() // tensor.shape[0]))
        elif key.endswith("weight"):
            value = 1.0 + 0.1 * u
        else:
            value = 0.02 * u
        state[key] = value.clone()
    return state


def small_vint() -> ViNT:
    """A small ViNT filled as the forward anchor's recipe does (a default-initialised EfficientNet in eval mode
    shrinks its signal to ~1e-2 and the outputs barely depend on the input, which would hide adapters)."""
    model = ViNT(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)
    model.load_state_dict(_filled_state_dict())
    return model


@pytest.fixture(scope="module")
def inputs() -> tuple[torch.Tensor, torch.Tensor]:
    gen = torch.Generator().manual_seed(1)
    return torch.randn(2, 6, 64, 85, generator=gen), torch.randn(2, 3, 64, 85, generator=gen)


@pytest.fixture(scope="module")
def base_outputs(inputs) -> tuple[torch.Tensor, torch.Tensor]:
    return run(small_vint(), inputs)


def randomise_lora_b(model: nn.Module, pattern: str = "", std: float = 0.05) -> None:
    """lora_B starts at zero (an identity adapter): make the adapters non-trivial."""
    gen = torch.Generator().manual_seed(2)
    with torch.no_grad():
        for name, param in model.named_parameters():
            if "lora_B" in name and re.search(pattern, name):
                param.copy_(torch.randn(param.shape, generator=gen) * std)


def run(model: nn.Module, inputs) -> tuple[torch.Tensor, torch.Tensor]:
    model.eval()
    with torch.no_grad():
        return model(*inputs)


def max_diff(a, b) -> float:
    return max((x - y).abs().max().item() for x, y in zip(a, b))


def assert_outputs_close(a, b) -> None:
    """Equal up to float32 rounding: 1e-5 relative (the outputs here reach ~1e2) and 1e-5 absolute."""
    for x, y in zip(a, b):
        torch.testing.assert_close(x, y, rtol=1e-5, atol=1e-5)


def lora_layer_names(model: nn.Module) -> list[str]:
    return [n for n, m in model.named_modules() if isinstance(m, BaseTunerLayer)]


def expected_lora_params(model: nn.Module, names: list[str], rank: int) -> int:
    """r*(in+out) per Linear, in_proj (E -> 3E) plus out_proj (E -> E) per MultiheadAttention,
    r*in*kh*kw + r*out per conv."""
    modules = dict(model.named_modules())
    total = 0
    for name in names:
        m = modules[name]
        if isinstance(m, nn.MultiheadAttention):
            total += rank * (m.embed_dim + 3 * m.embed_dim) + rank * (m.embed_dim + m.embed_dim)
        elif isinstance(m, nn.Linear):
            total += rank * (m.in_features + m.out_features)
        elif isinstance(m, nn.Conv2d):
            kh, kw = m.kernel_size
            total += rank * m.in_channels * kh * kw + rank * m.out_channels
        else:
            raise AssertionError(name)
    return total


def test_default_targets_and_trainable_count(caplog) -> None:
    reference = small_vint()
    names = resolve_targets(reference, None)
    assert names == [
        "compress_obs_enc", "compress_goal_enc",
        "decoder.sa_decoder.layers.0.self_attn",
        "decoder.sa_decoder.layers.0.linear1", "decoder.sa_decoder.layers.0.linear2",
        *[f"decoder.output_layers.{i}" for i in range(5)],
    ]
    total_before = sum(p.numel() for p in reference.parameters())
    with caplog.at_level(logging.INFO, logger="vint_adapt.lora"):
        model = apply_lora(small_vint(), rank=RANK, alpha=8)
    assert "trainable" in caplog.text
    trainable, total = trainable_parameters(model)
    expected = expected_lora_params(reference, names, RANK)
    assert trainable == expected
    assert total == total_before + expected
    # only LoRA tensors train: everything else, including the unused template layer, is frozen
    assert all(("lora_" in n) == p.requires_grad for n, p in model.named_parameters())
    # with the predictors too
    more = apply_lora(small_vint(), rank=RANK, targets=[*DEFAULT_TARGETS, "predictors"], verbose=False)
    assert trainable_parameters(more)[0] == expected + RANK * (32 + 1) + RANK * (32 + 12)


def test_sa_layer_never_adapted() -> None:
    model = apply_lora(small_vint(), rank=RANK, targets=[*DEFAULT_TARGETS, "predictors"], conv=True, verbose=False)
    assert not [n for n in lora_layer_names(model) if "sa_layer" in n]
    assert not [n for n, _ in model.named_parameters() if "sa_layer" in n and "lora_" in n]
    # a regex that would catch it (the layer has the same linear1/self_attn names) still leaves it alone
    model = apply_lora(small_vint(), rank=RANK, targets=[r"decoder\..*\.linear1"], verbose=False)
    assert lora_layer_names(model) == ["base_model.model.decoder.sa_decoder.layers.0.linear1"]
    with pytest.raises(ValueError, match="sa_layer"):
        apply_lora(small_vint(), targets=[r"decoder\.sa_layer\.linear1"], verbose=False)


@pytest.mark.parametrize(
    "target", ["decoder.sa_decoder.layers.0.self_attn.out_proj", r".*out_proj", r"decoder\..*_proj"]
)
def test_out_proj_target_refused(target: str) -> None:
    with pytest.raises(ValueError, match="out_proj"):
        apply_lora(small_vint(), targets=[target], verbose=False)


def test_attention_adapter_trains_out_proj_for_real(inputs, base_outputs) -> None:
    """Through the attention target out_proj is adapted and its adapter changes the output."""
    base = base_outputs
    model = apply_lora(small_vint(), rank=RANK, targets=["attention"], verbose=False)
    names = [n for n, _ in model.named_parameters() if "lora_B" in n]
    assert any("out_proj" in n for n in names) and any("out_proj" not in n for n in names)
    randomise_lora_b(model, pattern=r"out_proj\.lora_B")  # only the out_proj adapter is non-zero
    assert max_diff(run(model, inputs), base) > 1e-4
    # and it receives gradients in training
    model.train()
    dist, actions = model(*inputs)
    (dist.sum() + actions.sum()).backward()
    grads = {n: p.grad for n, p in model.named_parameters() if p.requires_grad}
    # every lora_B gets a gradient; lora_A only where its lora_B is non-zero (out_proj here)
    assert all(g is not None and g.abs().sum() > 0 for n, g in grads.items() if "lora_B" in n)
    assert all(g.abs().sum() > 0 for n, g in grads.items() if "out_proj.lora_A" in n)


@pytest.mark.parametrize("targets", [["feedforward"], ["attention"]])
def test_eval_outputs_change_and_fast_path_guard(inputs, base_outputs, targets) -> None:
    base = base_outputs
    model = apply_lora(small_vint(), rank=RANK, targets=targets, verbose=False)
    assert max_diff(run(model, inputs), base) == 0.0  # zero-initialised lora_B: the identity adapter
    randomise_lora_b(model)
    adapted = run(model, inputs)
    assert torch.backends.mha.get_fastpath_enabled()
    assert max_diff(adapted, base) > 1e-4
    # the trap: with the fused encoder-layer path allowed, eval mode would ignore the Transformer adapters
    layer = model.get_base_model().decoder.sa_decoder.layers[0]
    saved, layer.activation_relu_or_gelu = layer.activation_relu_or_gelu, 2
    try:
        bypassed = run(model, inputs)
    finally:
        layer.activation_relu_or_gelu = saved
    assert_outputs_close(bypassed, base)  # only Transformer adapters here: the fast path hides all of them


def test_eval_equals_merged_model(inputs, base_outputs) -> None:
    model = apply_lora(small_vint(), rank=RANK, verbose=False)
    randomise_lora_b(model)
    adapted = run(model, inputs)
    assert max_diff(adapted, base_outputs) > 1e-4  # the default targets change eval-mode outputs
    # merged against LoRA in float64: in float32 the merged weights' rounding, carried through tokens of ~1e2,
    # reaches 1.2e-5 on the distance output (~0.2) with one thread's summation order (seen under xdist)
    inputs64 = tuple(x.double() for x in inputs)
    model64 = copy.deepcopy(model).double()
    adapted64 = run(model64, inputs64)
    for x, y in zip(run(merge_lora(model64), inputs64), adapted64):
        torch.testing.assert_close(x, y, rtol=1e-9, atol=1e-9 * y.abs().max().item())
    merged = merge_lora(model)
    assert type(merged) is ViNT
    assert not lora_layer_names(merged)
    assert list(merged.state_dict()) == list(small_vint().state_dict())
    assert max_diff(run(merged, inputs), adapted) < 1e-3  # float32: the same outputs up to rounding
    assert max_diff(run(merged, inputs), base_outputs) > 1e-4
    # a plain model again: trainable as a fresh ViNT, the fused eval path allowed again
    assert all(p.requires_grad == ("sa_layer" not in n) for n, p in merged.named_parameters())
    assert merged.decoder.sa_decoder.layers[0].activation_relu_or_gelu == 2


def test_training_steps_touch_only_adapters(inputs, base_outputs) -> None:
    """A train-mode AdamW step: base weights and BatchNorm statistics stay bit-identical (peft's own MHA layer
    would add and subtract the delta around each call, drifting in_proj / out_proj by rounding)."""
    before = small_vint().state_dict()
    model = apply_lora(small_vint(), rank=RANK, conv=True, verbose=False)
    randomise_lora_b(model)
    optimizer = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad], lr=1e-2)
    model.train()
    dist, actions = model(*inputs)
    (dist.pow(2).mean() + actions.pow(2).mean()).backward()
    optimizer.step()
    after = base_state_dict(model)
    assert set(after) == set(before)
    assert all(torch.equal(before[k], after[k]) for k in before)
    assert max_diff(run(model, inputs), base_outputs) > 1e-4


def test_adapter_save_load_round_trip(tmp_path, inputs) -> None:
    backbone = small_vint()
    base_file = save_checkpoint(tmp_path / "backbone.pt", backbone.state_dict(), model_config=backbone.config_dict())
    model = apply_lora(small_vint(), rank=RANK, alpha=8, dropout=0.1, verbose=False)
    randomise_lora_b(model)
    adapted = run(model, inputs)
    path = save_lora(model, tmp_path / "adapter.pt", base_checkpoint=base_file)

    payload = load_checkpoint(path)
    keys = list(payload["state_dict"])
    assert keys and all("lora_A" in k or "lora_B" in k for k in keys)
    lora_numel = sum(v.numel() for v in payload["state_dict"].values())
    assert lora_numel == trainable_parameters(model)[0]
    assert payload["kind"] == "lora_adapter"
    assert payload["lora"] == {"rank": RANK, "alpha": 8.0, "dropout": 0.1, "targets": list(DEFAULT_TARGETS),
                               "conv": False, "modules_to_save": []}
    assert payload["base"]["checkpoint"] == str(base_file)
    assert payload["base"]["sha256"] == file_sha256(base_file)
    assert path.stat().st_size < 4 * lora_numel + 64_000  # the tensors plus small metadata

    base = small_vint()  # a real run rebuilds it from payload["base"]["checkpoint"]
    reloaded = load_lora(base, path)
    assert reloaded.get_base_model() is base
    out = run(reloaded, inputs)
    assert all(torch.equal(a, b) for a, b in zip(out, adapted))
    assert trainable_parameters(reloaded) == trainable_parameters(model)


def test_load_refuses_other_base_and_non_adapter(tmp_path) -> None:
    model = apply_lora(small_vint(), rank=RANK, verbose=False)
    path = save_lora(model, tmp_path / "adapter.pt")
    other = small_vint()
    with torch.no_grad():
        other.decoder.output_layers[0].bias[0] += 1e-3
    with pytest.raises(CheckpointError, match="sha256"):
        load_lora(other, path)
    load_lora(other, path, check_base=False)  # explicit override
    plain = save_checkpoint(tmp_path / "plain.pt", small_vint().state_dict())
    with pytest.raises(CheckpointError, match="not a LoRA adapter"):
        load_lora(small_vint(), plain)


def test_settings_dataclass_drives_apply(inputs) -> None:
    from dataclasses import asdict

    settings = LoraSettings(rank=2, alpha=4, targets=["mlp"])
    model = apply_lora(small_vint(), **asdict(settings), verbose=False)
    assert model.lora_settings == LoraSettings(rank=2, alpha=4.0, targets=["mlp"])
    assert {n.rsplit(".", 1)[0] for n in lora_layer_names(model)} == {"base_model.model.decoder.output_layers"}


def test_bad_targets_are_errors() -> None:
    with pytest.raises(ValueError, match="matches no adaptable module"):
        apply_lora(small_vint(), targets=["decoder.no_such_layer"], verbose=False)
    with pytest.raises(ValueError, match="cannot adapt"):  # depthwise conv (groups > 1)
        apply_lora(small_vint(), targets=[r"obs_encoder\._blocks\.1\._depthwise_conv"], verbose=False)
    with pytest.raises(ValueError, match="already holds peft adapters"):
        apply_lora(apply_lora(small_vint(), verbose=False), verbose=False)


def test_conv_lora(tmp_path, inputs, base_outputs) -> None:
    reference = small_vint()
    base_sd = reference.state_dict()
    base_out = base_outputs
    conv_names = [n for n in resolve_targets(reference, ["conv"])]
    assert "obs_encoder._conv_stem" in conv_names and "goal_encoder._conv_head" in conv_names
    assert all(isinstance(dict(reference.named_modules())[n], Conv2dStaticSamePadding) for n in conv_names)
    assert not [n for n in conv_names if "depthwise" in n]

    model = apply_lora(small_vint(), rank=RANK, conv=True, verbose=False)
    wrapped = {n.removeprefix("base_model.model.") for n in lora_layer_names(model)}
    assert set(conv_names) <= wrapped
    expected = expected_lora_params(reference, resolve_targets(reference, None, conv=True), RANK)
    assert trainable_parameters(model)[0] == expected
    # the base model's keys and values are unchanged by the conv swap
    sd = base_state_dict(model)
    assert set(sd) == set(base_sd) and all(torch.equal(sd[k], base_sd[k]) for k in base_sd)
    assert max_diff(run(model, inputs), base_out) == 0.0

    randomise_lora_b(model, pattern=r"_encoder\.")  # only the conv adapters
    adapted = run(model, inputs)
    assert max_diff(adapted, base_out) > 1e-4
    path = save_lora(model, tmp_path / "conv_adapter.pt")
    assert all("lora_" in k for k in load_checkpoint(path)["state_dict"])
    assert all(torch.equal(a, b) for a, b in zip(run(load_lora(small_vint(), path), inputs), adapted))

    # merging is exact per conv (stem with its asymmetric static padding, 1x1 convs, squeeze-excite with bias)
    gen = torch.Generator().manual_seed(3)
    probes, before = {}, {}
    for name in conv_names:
        wrapper = model.get_base_model().get_submodule(name)
        probes[name] = torch.randn(2, wrapper.get_base_layer().in_channels, 9, 11, generator=gen)
        with torch.no_grad():
            before[name] = wrapper(probes[name])
    inputs64 = tuple(x.double() for x in inputs)
    model64 = copy.deepcopy(model).double()
    adapted64 = run(model64, inputs64)
    merged = merge_lora(model)
    assert list(merged.state_dict()) == list(base_sd)
    assert type(merged.obs_encoder._conv_stem) is Conv2dStaticSamePadding
    assert type(merged.obs_encoder._bn0) is nn.BatchNorm2d
    for name in conv_names:
        conv = merged.get_submodule(name)
        assert type(conv) is Conv2dStaticSamePadding
        with torch.no_grad():
            scale = before[name].abs().max().item()  # float32 merge: rounding relative to the output size
            torch.testing.assert_close(conv(probes[name]), before[name], rtol=1e-5, atol=1e-5 * max(1.0, scale))
    # end to end in float64: the anchor-filled encoders amplify float32 rounding of the merged weights to
    # ~1e-3 relative at the outputs (and, with another thread count's summation order, past any fixed bound)
    for x, y in zip(run(merge_lora(model64), inputs64), adapted64):
        torch.testing.assert_close(x, y, rtol=1e-9, atol=1e-9 * y.abs().max().item())


def test_conv_lora_on_the_fast_kernels(inputs) -> None:
    """LoRA sees the same modules whether or not the fast kernels were swapped in first (one surgery mechanism):
    the adapted convs take LoRA's class, the others stay fast, and the outputs equal the plain model's."""
    plain = apply_lora(small_vint(), rank=RANK, conv=True, verbose=False)
    fast = apply_lora(optimize_for_speed(small_vint()), rank=RANK, conv=True, verbose=False)
    assert lora_layer_names(fast) == lora_layer_names(plain)
    assert trainable_parameters(fast)[0] == trainable_parameters(plain)[0]
    randomise_lora_b(plain, pattern=r"_encoder\.")
    fast.load_state_dict(plain.state_dict())  # the same adapter values (peft draws lora_A from the global RNG)
    encoder = fast.get_base_model().obs_encoder
    assert isinstance(encoder._blocks[0]._depthwise_conv, FastConv2dStaticSamePadding)  # never adapted: still fast
    assert not isinstance(encoder._conv_stem.get_base_layer(), FastConv2dStaticSamePadding)
    # as close as the fast kernels alone are to the plain ones (the anchor-filled encoders amplify float32
    # rounding to ~1e-3 relative at the outputs), far closer than what the adapters change
    adapted = run(plain, inputs)
    assert max_diff(adapted, run(small_vint(), inputs)) > 1.0
    for x, y in zip(run(fast, inputs), adapted):
        torch.testing.assert_close(x, y, rtol=1e-2, atol=1e-2 * y.abs().max().item())
    merged = merge_lora(fast)
    assert type(merged.obs_encoder._conv_stem) is Conv2dStaticSamePadding


def test_modules_to_save_for_new_goal_adapter(tmp_path, inputs) -> None:
    """A module trained in full (e.g. a new goal adapter's compressor) is saved with the adapter."""
    model = apply_lora(
        small_vint(), rank=RANK, targets=["attention"], modules_to_save=["compress_goal_enc"], verbose=False
    )
    trainable, _ = trainable_parameters(model)
    reference = small_vint()
    assert trainable == expected_lora_params(reference, resolve_targets(reference, ["attention"]), RANK) + sum(
        p.numel() for p in reference.compress_goal_enc.parameters()
    )
    with torch.no_grad():
        for name, param in model.named_parameters():
            if "modules_to_save" in name:
                param.add_(0.01)
    adapted = run(model, inputs)
    path = save_lora(model, tmp_path / "adapter.pt")
    keys = list(load_checkpoint(path)["state_dict"])
    assert any("compress_goal_enc" in k for k in keys) and not any("obs_encoder" in k for k in keys)
    assert all(torch.equal(a, b) for a, b in zip(run(load_lora(small_vint(), path), inputs), adapted))
    merged = merge_lora(model)
    assert list(merged.state_dict()) == list(reference.state_dict())
    assert_outputs_close(run(merged, inputs), adapted)
