"""The rolling-cache policy equals the full forward step by step; TorchScript export matches eager."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from vint_adapt import ViNT
from vint_adapt.data.transforms import normalize_frames
from vint_adapt.inference import ViNTPolicy, export_torchscript, fold_batchnorm, load_torchscript
from vint_adapt.registry import get_adapter



# compare the same attention kernels in both models (the switch is restored afterwards)
pytestmark = pytest.mark.usefixtures("no_mha_fastpath")


def small_vint(context: int = 2) -> ViNT:
    torch.manual_seed(0)
    model = ViNT(context_size=context, mha_num_attention_layers=1)
    # non-trivial BN statistics so BN folding is actually exercised
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.running_mean.uniform_(-0.2, 0.2)
                m.running_var.uniform_(0.5, 1.5)
                m.weight.uniform_(0.5, 1.5)
                m.bias.uniform_(-0.2, 0.2)
    return model.eval()


def frame_stream(steps: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, size=(steps, 64, 85, 3), dtype=np.uint8)


def to_chw(frames: np.ndarray) -> torch.Tensor:
    return normalize_frames(torch.from_numpy(frames).permute(0, 3, 1, 2))  # [k, 3, H, W]


@pytest.mark.parametrize("optimize,trace", [(True, True), (True, False), (False, False)],
                         ids=["traced", "eager_optimized", "plain"])
def test_policy_equals_full_forward_over_steps_image_goal(optimize: bool, trace: bool) -> None:
    model = small_vint(context=2)
    policy = ViNTPolicy(model, optimize=optimize, trace=trace)
    stream = frame_stream(4)
    goal = frame_stream(1, seed=9)[0]
    frames = to_chw(stream)
    goal_t = to_chw(goal[None])
    for t in range(len(stream)):
        dist, actions = policy.step(stream[t], goal)
        window = [frames[0] if i < 0 else frames[i] for i in range(t - 2, t + 1)]
        with torch.no_grad():
            d_ref, a_ref = model(torch.cat(window, dim=0)[None], goal_t)
        torch.testing.assert_close(dist, d_ref, rtol=0, atol=1e-5)
        torch.testing.assert_close(actions, a_ref, rtol=0, atol=1e-5)
    policy.reset()
    d_again, _ = policy.step(stream[0], goal)
    with torch.no_grad():
        d_first, _ = model(frames[0].repeat(3, 1, 1)[None], goal_t)
    torch.testing.assert_close(d_again, d_first, rtol=0, atol=1e-5)


def test_policy_gps_batch_of_envs() -> None:
    model = small_vint(context=1)
    model.set_goal_encoder(get_adapter("gps")(token_dim=512))
    model.eval()
    policy = ViNTPolicy(model)
    stream = to_chw(frame_stream(4)).reshape(2, 2, 3, 64, 85)  # 2 steps x 2 envs
    goal = torch.tensor([[1.0, 0.5], [2.0, -1.0]])
    policy.step(stream[0], goal)
    dist, actions = policy.step(stream[1], goal)
    with torch.no_grad():
        d_ref, a_ref = model(torch.cat([stream[0], stream[1]], dim=1), goal)
    torch.testing.assert_close(actions, a_ref, rtol=0, atol=1e-5)
    torch.testing.assert_close(dist, d_ref, rtol=0, atol=1e-5)
    # a new batch size after a reset gets its own traced graph, not the batch-2 one
    policy.reset()
    policy.step(stream[0][:1], goal[:1])
    dist, actions = policy.step(stream[1][:1], goal[:1])
    torch.testing.assert_close(actions, a_ref[:1], rtol=0, atol=1e-5)
    assert len(policy._encode_frame._graphs) == 2


def test_bf16_decoder_stays_close_to_fp32() -> None:
    model = small_vint(context=1)
    model.set_goal_encoder(get_adapter("gps")(token_dim=512))
    model.eval()
    exact, fast = ViNTPolicy(model), ViNTPolicy(model, decoder_dtype=torch.bfloat16)
    assert next(fast.model.decoder.parameters()).dtype == torch.bfloat16
    assert next(fast.model.obs_encoder.parameters()).dtype == torch.float32
    goal = torch.tensor([[4.0, 1.0]])
    for frame in frame_stream(3):
        d0, a0 = exact.step(frame, goal)
        d1, a1 = fast.step(frame, goal)
        assert a1.dtype == torch.float32
        # bf16 keeps 8 bits of mantissa: outputs within a few 1e-2 of fp32 (normalised units; 1 unit = one
        # waypoint spacing, 2 m in the target town)
        torch.testing.assert_close(a1, a0, rtol=0, atol=5e-2)
        torch.testing.assert_close(d1, d0, rtol=0.02, atol=5e-2)
    with pytest.raises(ValueError, match="optimize=True"):
        ViNTPolicy(model, optimize=False, decoder_dtype=torch.bfloat16)


def test_policy_leaves_callers_model_untouched() -> None:
    model = small_vint(context=1)
    keys = list(model.state_dict())
    ViNTPolicy(model)
    assert list(model.state_dict()) == keys


def test_fold_batchnorm_is_exact_in_eval() -> None:
    import copy

    model = small_vint(context=1)
    folded = fold_batchnorm(copy.deepcopy(model))
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in folded.modules())
    obs, goal = torch.randn(2, 6, 64, 85), torch.randn(2, 3, 64, 85)
    with torch.no_grad():
        torch.testing.assert_close(folded(obs, goal)[1], model(obs, goal)[1], rtol=0, atol=1e-5)


def test_torchscript_export_matches_eager(tmp_path) -> None:
    model = small_vint(context=1)
    path = tmp_path / "vint.pt"
    export_torchscript(model, str(path))
    loaded = load_torchscript(str(path))
    obs, goal = torch.randn(3, 6, 64, 85), torch.randn(3, 3, 64, 85)
    with torch.no_grad():
        d0, a0 = model(obs, goal)
        d1, a1 = loaded(obs, goal)
    torch.testing.assert_close(d1, d0, rtol=0, atol=1e-5)
    torch.testing.assert_close(a1, a0, rtol=0, atol=1e-5)
