"""LoRA recipes through the real Hydra entry point on the tiny dataset: task=lora_finetune (image goals) and
task=gps_adapt finetune=lora (LoRA on the backbone, the new GPS adapter trained in full).

Checked per run: the printed / summarised trainable-parameter count is the LoRA one (far below full
fine-tuning), ``lora_adapter`` holds only LoRA tensors (+ the GPS adapter as ``modules_to_save``), and the
merged ``model.pt`` reproduces the adapter loaded on its base with :func:`vint_adapt.lora.load_lora`.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import torch

from tests.conftest import TINY, run_cli
from vint_adapt.checkpoint import load_checkpoint
from vint_adapt.lora import ADAPTER_KIND, apply_lora, load_lora, trainable_parameters
from vint_adapt.model.vint import ViNT
from vint_adapt.training.build import build_goal_encoder, count_parameters, load_model

RUNS = {"lora_finetune": "image", "gps_adapt": "gps"}  # task -> goal adapter
PEFT_PREFIX = "base_model.model."
GPS_PREFIXES = (PEFT_PREFIX + "goal_encoder.", PEFT_PREFIX + "compress_goal_enc.")


@pytest.fixture(scope="module")
def lora_sweep(workspace: Path, tiny_backbone: Path, monkeypatch_module) -> dict[str, tuple[Path, str]]:
    """Both LoRA runs in one Hydra multirun: task -> (job dir, the job's stdout)."""
    sweep = workspace / "sweep_lora"
    # one intra-op thread: the tiny model is overhead-bound and 2 OpenMP threads on a busy 2-core box spin
    monkeypatch_module.setenv("OMP_NUM_THREADS", "1")
    proc = run_cli(
        "-m", f"task={','.join(RUNS)}", "finetune=lora", *TINY, f"backbone.checkpoint={tiny_backbone}",
        f"paths.cache_dir={workspace / '.cache'}", f"hydra.sweep.dir={sweep}", cwd=workspace,
    )
    jobs = {}
    for job in sorted(p for p in sweep.iterdir() if p.is_dir() and p.name.isdigit()):
        task = json.loads((job / "summary.json").read_text())["task"]
        jobs[task] = (job, proc.stdout)
    assert sorted(jobs) == sorted(RUNS)
    return jobs


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as mp:
        yield mp


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def _tiny_vint(adapter: str) -> ViNT:
    model = ViNT(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)
    if adapter != "image":
        model.set_goal_encoder(build_goal_encoder(adapter, {}, model))
    return model


def _inputs(adapter: str) -> tuple[torch.Tensor, torch.Tensor]:
    gen = torch.Generator().manual_seed(0)
    obs = torch.randn(3, 6, 64, 85, generator=gen)
    goal = torch.randn(3, 3, 64, 85, generator=gen) if adapter == "image" else torch.randn(3, 2, generator=gen) * 4
    return obs, goal


def _outputs(model: torch.nn.Module, adapter: str) -> torch.Tensor:
    model.eval()
    with torch.no_grad():
        dist, actions = model(*_inputs(adapter))
    return torch.cat([dist.flatten(), actions.flatten()])


@pytest.mark.parametrize("task", list(RUNS))
def test_trainable_parameters_are_lora_only(lora_sweep, task: str) -> None:
    job, stdout = lora_sweep[task]
    adapter = RUNS[task]
    summary = json.loads((job / "summary.json").read_text())
    assert summary["lora"] is True and summary["adapter"] == adapter and summary["global_steps"] == 2
    n_trainable, n_total = summary["trainable_params"], summary["total_params"]
    assert f"{task}: {n_trainable:,} of {n_total:,} parameters trainable" in stdout

    # the same count from the LoRA settings the run recorded, on a fresh model of the same architecture
    payload = load_checkpoint(job / "lora_adapter")
    fresh = apply_lora(_tiny_vint(adapter), **payload["lora"], verbose=False)
    assert trainable_parameters(fresh)[0] == n_trainable
    full, _ = count_parameters(_tiny_vint(adapter))  # what full fine-tuning of this model trains
    lora_part = sum(v.numel() for k, v in payload["state_dict"].items() if ".lora_" in k)
    assert 0 < lora_part < 0.01 * full
    if adapter == "image":
        assert n_trainable == lora_part
    else:  # the new GPS adapter trains in full, everything else through LoRA
        gps = sum(p.numel() for p in build_goal_encoder("gps", {}, _tiny_vint("image")).parameters())
        assert n_trainable == lora_part + gps
    assert n_trainable < 0.5 * full


@pytest.mark.parametrize("task", list(RUNS))
def test_adapter_file_holds_only_lora_tensors(lora_sweep, task: str) -> None:
    job, _ = lora_sweep[task]
    payload = load_checkpoint(job / "lora_adapter")
    assert payload["kind"] == ADAPTER_KIND
    state = payload["state_dict"]
    lora_keys = [k for k in state if re.search(r"\.lora_[AB]\.", k)]
    others = sorted(set(state) - set(lora_keys))
    assert lora_keys and all(k.startswith(PEFT_PREFIX) for k in state)
    targets = {k.split(".lora_")[0] for k in lora_keys}
    assert any("self_attn" in t for t in targets) and any("output_layers" in t for t in targets)
    untouchable = tuple(PEFT_PREFIX + p for p in ("obs_encoder", "goal_encoder", "decoder.sa_layer"))
    assert not any(t.startswith(untouchable) for t in targets), sorted(targets)
    if RUNS[task] == "image":
        assert not others, others[:5]
    else:  # modules_to_save: exactly the GPS adapter's weights
        assert others and all(k.startswith(GPS_PREFIXES) for k in others), others[:5]
        gps = build_goal_encoder("gps", {}, _tiny_vint("image")).state_dict()
        assert {k[len(PEFT_PREFIX + "goal_encoder."):] for k in others} == set(gps)
    trained_nonzero = [k for k in lora_keys if ".lora_B." in k and state[k].abs().max() > 0]
    assert trained_nonzero, "lora_B starts at zero: two steps must have moved some of it"


@pytest.mark.parametrize("task", list(RUNS))
def test_merged_model_reproduces_adapter_on_base(lora_sweep, tiny_backbone: Path, task: str) -> None:
    job, _ = lora_sweep[task]
    adapter = RUNS[task]
    merged = load_model(job / "model.pt")
    assert not any("lora" in k for k in merged.state_dict())
    base = load_model(tiny_backbone)
    base_out = _outputs(base, adapter) if adapter == "image" else None
    if adapter != "image":
        base.set_goal_encoder(build_goal_encoder(adapter, {}, base))
    on_base = load_lora(base, job / "lora_adapter", check_base=True)
    got, want = _outputs(merged, adapter), _outputs(on_base, adapter)
    torch.testing.assert_close(got, want, rtol=1e-5, atol=1e-5)
    if base_out is not None:  # and the adapter is not a no-op on the base
        assert (want - base_out).abs().max() > 1e-4


def test_gps_lora_base_check_ignores_the_replaced_adapter_init(lora_sweep, tiny_backbone: Path) -> None:
    """The base hash covers the referenced backbone only, not the replaced goal adapter's random init."""
    job, _ = lora_sweep["gps_adapt"]
    base = load_model(tiny_backbone)
    base.set_goal_encoder(build_goal_encoder("gps", {}, base))
    load_lora(base, job / "lora_adapter", check_base=True)
