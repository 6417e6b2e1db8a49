"""Every training regime runs through the real Hydra entry point on tiny collected data."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from tests.conftest import TINY, compose_config, hydra_context, run_cli
from vint_adapt.checkpoint import load_checkpoint
from vint_adapt.config import validate
from vint_adapt.evaluation.runner import EvalConfig, evaluate
from vint_adapt.train import build_run_model, pretrained_backbone
from vint_adapt.training.build import load_model

REGIMES = ["image_finetune", "frozen_encoder", "scratch", "gps_adapt", "command_adapt"]
BACKBONE_PREFIXES = ("obs_encoder.", "compress_obs_enc.", "decoder.", "dist_predictor.", "action_predictor.")


def _state(model: torch.nn.Module, prefix: str) -> dict[str, torch.Tensor]:
    return {k: v for k, v in model.state_dict().items() if k.startswith(prefix)}


def _same(a: dict[str, torch.Tensor], b: dict[str, torch.Tensor]) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


@pytest.fixture(scope="module")
def regime_sweep(workspace: Path, tiny_backbone: Path) -> dict[str, Path]:
    sweep = workspace / "sweep_regimes"
    run_cli(
        "-m", f"task={','.join(REGIMES)}", *TINY, f"backbone.checkpoint={tiny_backbone}",
        f"paths.cache_dir={workspace / '.cache'}", f"hydra.sweep.dir={sweep}", cwd=workspace,
    )
    jobs = {}
    for job in sorted(p for p in sweep.iterdir() if p.is_dir() and p.name.isdigit()):
        jobs[json.loads((job / "summary.json").read_text())["task"]] = job
    return jobs


def test_each_regime_writes_config_metrics_and_checkpoints(regime_sweep: dict[str, Path]) -> None:
    assert sorted(regime_sweep) == sorted(REGIMES)
    for task, job in regime_sweep.items():
        summary = json.loads((job / "summary.json").read_text())
        assert summary["global_steps"] == 2, task
        assert (job / "resolved_config.yaml").read_text().count(f"name: {task}") >= 1
        assert (job / "checkpoints" / "last.ckpt").is_file(), task
        assert (job / "model.pt").is_file(), task
        rows = list(csv.DictReader(open(job / "csv" / "metrics.csv")))
        losses = [float(r["train/total_loss_step"]) for r in rows if r.get("train/total_loss_step")]
        assert losses and all(l == l and l < 1e6 for l in losses), task  # finite, logged
        assert any(r.get("val/total_loss") for r in rows), f"{task}: no validation metrics"
        # the distance head is measured at every validation (MAE on positives, rank correlation, negative AUC)
        assert any(r.get("val/dist_mae") and float(r["val/dist_mae"]) >= 0 for r in rows), task
        assert all(key in rows[0] for key in ("val/dist_spearman", "val/dist_negative_auc")), task
        load_model(job / "model.pt")  # every run's output rebuilds from the weights-only file


def test_pretrained_regimes_start_from_the_backbone_and_scratch_does_not(
    regime_sweep: dict[str, Path], tiny_backbone: Path
) -> None:
    base = load_model(tiny_backbone)
    summaries = {t: json.loads((j / "summary.json").read_text()) for t, j in regime_sweep.items()}
    assert summaries["scratch"]["trainable_params"] == summaries["image_finetune"]["trainable_params"]
    # 2 steps at lr 1e-4 keep a fine-tuned model within ~2e-4 of its start; scratch is another random init
    for task in ("image_finetune", "scratch"):
        model = load_model(regime_sweep[task] / "model.pt")
        delta = (model.decoder.output_layers[0].weight - base.decoder.output_layers[0].weight).abs().max()
        if task == "scratch":
            assert delta > 0.01
        else:
            assert 0 < delta < 1e-3
    gps = load_model(regime_sweep["gps_adapt"] / "model.pt")
    assert type(gps.goal_encoder).__name__ == "GPSAdapter"


def test_frozen_encoder_keeps_encoders_bit_identical(regime_sweep: dict[str, Path], tiny_backbone: Path) -> None:
    base = load_model(tiny_backbone)
    tuned = load_model(regime_sweep["frozen_encoder"] / "model.pt")
    for prefix in ("obs_encoder.", "goal_encoder."):  # weights *and* BN running statistics
        assert _same(_state(base, prefix), _state(tuned, prefix)), prefix
    assert not torch.equal(base.action_predictor[0].weight, tuned.action_predictor[0].weight)
    ckpt = torch.load(regime_sweep["frozen_encoder"] / "checkpoints" / "last.ckpt", weights_only=False)
    n_trainable = sum(1 for k in ckpt["state_dict"] if not k.startswith(("model.obs_encoder", "model.goal_encoder"))
                      and not k.startswith("model.decoder.sa_layer") and not k.endswith(("running_mean", "running_var", "num_batches_tracked", "pos_enc")))
    assert len(ckpt["optimizer_states"][0]["state"]) == n_trainable  # no optimizer state for frozen parts


def test_adapter_only_training_on_frozen_backbone(workspace: Path, tiny_backbone: Path) -> None:
    run_dir = workspace / "gps_adapter_only"
    run_cli("task=gps_adapt", "task.freeze=[backbone]", *TINY, f"backbone.checkpoint={tiny_backbone}",
            "+task.goal_options.min_horizon_s=0.75", "+task.goal_options.lead_s=0.8",
            f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={run_dir}", cwd=workspace)
    base, tuned = load_model(tiny_backbone), load_model(run_dir / "model.pt")
    # the goal task's options travel with the model, so evaluation gives the goal with the lead it was set to
    # (resolved: the window's other end at its default, so a later change of default does not change this model)
    assert load_checkpoint(run_dir / "model.pt")["goal_options"] == {"min_horizon_s": 0.75, "max_horizon_s": 1.0,
                                                                    "lead_s": 0.8}
    settings = EvalConfig(episodes=1, max_steps=2, pictures=False, traffic=False)
    assert evaluate("val", run_dir / "model.pt", settings)["goal_lead_s"] == pytest.approx(0.8)
    for prefix in BACKBONE_PREFIXES:
        assert _same(_state(base, prefix), _state(tuned, prefix)), prefix
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["trainable_params"] == sum(p.numel() for p in tuned.goal_encoder.parameters())
    # only what trained is saved separately, on top of the referenced backbone, and rebuilds identically
    partial = torch.load(run_dir / "trained_parts.pt", weights_only=True)
    assert partial["base_checkpoint"] == str(tiny_backbone)
    statistics = ("running_mean", "running_var")  # every BN's, with or without optim.recalibrate_frozen_bn
    assert all(k.startswith("goal_encoder.") or k.endswith(statistics) for k in partial["state_dict"])
    assert any(k.startswith("obs_encoder.") for k in partial["state_dict"])
    rebuilt = load_model(run_dir / "trained_parts.pt")
    assert _same(rebuilt.state_dict(), tuned.state_dict())


@pytest.mark.parametrize("recipe, adapter", [("gps_frozen_encoder", "GPSAdapter"),
                                             ("command_frozen_encoder", "CommandAdapter")])
def test_frozen_encoder_recipes_train_all_but_the_observation_encoder(
    workspace: Path, tiny_backbone: Path, recipe: str, adapter: str
) -> None:
    """The frozen-encoder recipes (GPS, chosen on val, and its routing counterpart): the encoder stays the
    backbone's (its features cached), the decoder, heads and a new adapter train, after the goal tokens are
    scaled and the decoder's dormant units revived."""
    run_dir = workspace / recipe
    tiny = [o for o in TINY if not o.startswith("trainer.max_epochs")]
    run_cli(f"task={recipe}", *tiny, "trainer.max_epochs=1", "trainer.max_steps=2",
            f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}",
            f"hydra.run.dir={run_dir}", cwd=workspace)
    log = (run_dir / "__main__.log").read_text()
    assert "training steps skip the encoder" in log and "goal tokens scaled" in log and "revived dormant" in log
    base, tuned = load_model(tiny_backbone), load_model(run_dir / "model.pt")
    assert _same(_state(base, "obs_encoder."), _state(tuned, "obs_encoder."))
    for prefix in ("decoder.output_layers.", "decoder.sa_decoder.", "action_predictor."):
        assert not _same(_state(base, prefix), _state(tuned, prefix)), prefix
    assert type(tuned.goal_encoder).__name__ == adapter


def test_adapter_only_steps_train_the_adapter_as_on_a_frozen_backbone_then_everything(
    workspace: Path, tiny_backbone: Path
) -> None:
    """optim.adapter_only_steps=2: the first 2 steps are exactly a frozen-backbone run's, then all parts train."""
    tiny = [o for o in TINY if not o.startswith(("trainer.max_epochs", "trainer.limit_train_batches"))]
    common = ["task=gps_adapt", *tiny, "trainer.max_epochs=2", "trainer.limit_train_batches=2",
              "optim.schedule=constant", "data.feature_cache=false", f"backbone.checkpoint={tiny_backbone}",
              f"paths.cache_dir={workspace / '.cache'}"]
    runs = {
        "frozen": ["task.freeze=[backbone]", "trainer.max_steps=2"],
        "held": ["optim.adapter_only_steps=2", "trainer.max_steps=2"],
        "released": ["optim.adapter_only_steps=2", "trainer.max_steps=4"],
    }
    models = {}
    for name, overrides in runs.items():
        run_dir = workspace / f"adapter_only_steps_{name}"
        run_cli(*common, *overrides, f"hydra.run.dir={run_dir}", cwd=workspace)
        models[name] = load_model(run_dir / "model.pt")
    base = load_model(tiny_backbone)
    for prefix in BACKBONE_PREFIXES:  # held back: not a bit of the backbone (BN statistics included) moved
        assert _same(_state(base, prefix), _state(models["held"], prefix)), prefix
    frozen, held = _state(models["frozen"], "goal_encoder."), _state(models["held"], "goal_encoder.")
    assert frozen.keys() == held.keys() and all(torch.allclose(frozen[k], held[k], atol=1e-6) for k in frozen)
    assert not _same(_state(base, "goal_encoder."), held)
    for prefix in BACKBONE_PREFIXES:  # released after step 2: every part trains
        assert not _same(_state(base, prefix), _state(models["released"], prefix)), prefix


def test_negative_adapter_only_steps_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match=r"optim.adapter_only_steps must be >= 0, got -1"):
        validate(compose_config("task=gps_adapt", "optim.adapter_only_steps=-1", "paths.cache_dir=unused"))


def test_bf16_mixed_whole_model_run_with_adapter_lr(workspace: Path, tiny_backbone: Path) -> None:
    """trainer.precision=bf16-mixed on CPU (depthwise convs kept fp32) with a separate adapter lr trains."""
    run_dir = workspace / "gps_bf16_adapter_lr"
    run_cli("task=gps_adapt", "trainer.precision=bf16-mixed", "optim.adapter_lr=1e-3", *TINY,
            f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}",
            f"hydra.run.dir={run_dir}", cwd=workspace)
    losses = [float(r["train/total_loss_step"]) for r in csv.DictReader(open(run_dir / "csv" / "metrics.csv"))
              if r.get("train/total_loss_step")]
    assert losses and all(np.isfinite(losses))
    base, tuned = load_model(tiny_backbone), load_model(run_dir / "model.pt")
    assert tuned.obs_encoder._conv_stem.weight.dtype == torch.float32  # weights stay fp32
    assert not _same(_state(base, "obs_encoder."), _state(tuned, "obs_encoder."))  # the whole model trained


def test_warmup_counts_the_loaders_batches_when_max_steps_ends_the_run(workspace: Path, tiny_backbone: Path) -> None:
    """warmup_epochs is in epochs of the real loader, also when max_steps stops a run long before max_epochs."""
    run_dir = workspace / "gps_warmup_max_steps"
    tiny = [o for o in TINY if not o.startswith(("trainer.max_epochs", "trainer.limit_train_batches"))]
    run_cli("task=gps_adapt", "task.freeze=[backbone]", *tiny, "trainer.max_epochs=1000", "trainer.max_steps=6",
            "trainer.limit_train_batches=3", "optim.warmup_epochs=1", "optim.lr=1e-3",
            f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}",
            f"hydra.run.dir={run_dir}", cwd=workspace)
    rows = [r for r in csv.DictReader(open(run_dir / "csv" / "metrics.csv")) if r.get("lr-AdamW")]
    lrs = {int(r["step"]): float(r["lr-AdamW"]) for r in rows}
    # one epoch = 3 batches: lr 0, 1/3, 2/3 of the peak, then the peak and a cosine decay over the last 3 steps
    assert [round(lrs[s] / 1e-3, 3) for s in range(6)] == [0.0, 0.333, 0.667, 1.0, 0.75, 0.25]


def test_resume_after_kill_matches_uninterrupted_run(workspace: Path, tiny_backbone: Path) -> None:
    tiny = [o for o in TINY if not o.startswith(("trainer.max_epochs", "trainer.limit_train_batches"))]
    common = [*tiny, "trainer.max_epochs=3", "trainer.limit_train_batches=3",
              f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}",
              "task=image_finetune", "data.colour_jitter=0.5"]  # the resumed run redraws the same colour maps
    straight_dir, killed_dir = workspace / "resume_straight", workspace / "resume_killed"
    run_cli(*common, f"hydra.run.dir={straight_dir}", cwd=workspace)

    proc = subprocess.Popen([sys.executable, "-m", "vint_adapt", *common, f"hydra.run.dir={killed_dir}"],
                            cwd=workspace, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env={**os.environ, "PYTHONWARNINGS": "ignore"})
    first_epoch = killed_dir / "checkpoints" / "last.ckpt"
    deadline = time.time() + 300
    while not list((killed_dir / "checkpoints").glob("best-epoch=1*")) and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)  # let epoch 1's checkpoints finish writing; epoch 2 (several seconds) is cut short
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run finished before it could be killed"
    assert first_epoch.is_file() and not (killed_dir / "model.pt").exists()
    timer_state = next(v for k, v in torch.load(first_epoch, weights_only=True)["callbacks"].items() if "Timer" in k)
    seconds_before_kill = timer_state["time_elapsed"]["train"]

    run_cli(*common, f"hydra.run.dir={killed_dir}", "task.resume=auto", cwd=workspace)
    # the training time adds up both segments, not the last one alone
    assert json.loads((killed_dir / "train_summary.json").read_text())["train_seconds"] > seconds_before_kill > 0
    a, b = load_model(straight_dir / "model.pt"), load_model(killed_dir / "model.pt")
    for key, value in a.state_dict().items():
        torch.testing.assert_close(b.state_dict()[key], value, rtol=0, atol=1e-6, msg=key)
    # the metrics log survives the resume: the same steps as the uninterrupted run, each once
    def steps(run_dir: Path) -> list[int]:
        with (run_dir / "csv" / "metrics.csv").open() as fh:
            return sorted(int(float(row["step"])) for row in csv.DictReader(fh) if row.get("train/total_loss_step"))
    assert steps(killed_dir) == steps(straight_dir) and len(steps(straight_dir)) == 9
    assert not (killed_dir / "csv" / "metrics_before_resume.csv").exists()


def test_wrong_types_and_unknown_choices_are_clear_errors(workspace: Path) -> None:
    """Composed as the CLI composes them (no subprocess): each error names the key and, for a choice, the options."""
    with pytest.raises(Exception, match="max_steps"):
        compose_config("trainer.max_steps=abc")
    with pytest.raises(Exception) as unknown_task:
        compose_config("task=nope")
    assert "gps_adapt" in str(unknown_task.value) and "scratch" in str(unknown_task.value)
    with pytest.raises(ValueError, match="task.freeze") as unknown_freeze:
        validate(compose_config("task.freeze=[wheels]"))
    assert "obs_encoder" in str(unknown_freeze.value)
    with pytest.raises(Exception, match="hourz"):
        compose_config("data.hourz=1")
    # closed-set keys are Enums in the schema: composition itself refuses a value outside them, listing them
    for override, choices in (("optim.schedule=cosin", "cosine, constant"), ("task.kind=trian", "train, collect"),
                              ("eval.goal_pace=fast", "route, cruise"), ("policy=random", "checkpoint, oracle"),
                              ("task.init=imagenet", "pretrained, scratch"), ("graph.distance=euclid", "model, oracle")):
        with pytest.raises(Exception) as wrong_choice:
            compose_config(override)
        message = f"{wrong_choice.value} {wrong_choice.value.__cause__}"  # Hydra prints both, as here
        assert override.split("=")[0] in message and choices in message, message
    # and a valid one reads as its plain string
    cfg = compose_config("optim.schedule=constant")
    assert cfg.optim.schedule == "constant" and f"{cfg.optim.schedule}" == "constant"
    with pytest.raises(Exception) as unknown_adapter:
        build_run_model(compose_config("adapter.name=sonar", *TINY, "task.init=scratch", "paths.cache_dir=unused"))
    message = str(unknown_adapter.value)
    assert "sonar" in message and "gps" in message and "command" in message


def test_colour_jitter_through_the_cached_frozen_encoder_is_a_clear_error(workspace: Path, tiny_backbone: Path) -> None:
    proc = run_cli("task=gps_adapt", "task.freeze=[backbone]", "data.colour_jitter=0.5", *TINY,
                   f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}",
                   f"hydra.run.dir={workspace / 'jitter_frozen'}", cwd=workspace, check=False)
    assert proc.returncode != 0 and "data.colour_jitter=0.5" in proc.stderr and "data.feature_cache=false" in proc.stderr


def test_lateral_shift_through_the_cached_frozen_encoder_is_a_clear_error(workspace: Path, tiny_backbone: Path) -> None:
    proc = run_cli("task=gps_frozen_encoder", "data.lateral_shift=0.5", *TINY, f"backbone.checkpoint={tiny_backbone}",
                   f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={workspace / 'shift_frozen'}",
                   cwd=workspace, check=False)
    assert proc.returncode != 0 and "data.lateral_shift" in proc.stderr and "frozen encoder" in proc.stderr
    assert "data.feature_cache=false" in proc.stderr  # the way to shift through a frozen encoder


def test_missing_backbone_names_the_command(workspace: Path) -> None:
    empty = f"paths.cache_dir={workspace / 'empty_cache'}"
    with hydra_context() as compose:
        with pytest.raises(FileNotFoundError, match="python -m vint_adapt task=pretrain "):
            pretrained_backbone(compose("task=gps_adapt", "task.auto_pretrain=false", *TINY, empty))
        # the on-demand pretraining runs the recipe task.pretrain_recipe names, for this run's architecture
        with pytest.raises(FileNotFoundError, match="python -m vint_adapt task=pretrain_small backbone.context_size=1"):
            pretrained_backbone(compose("task=gps_adapt", "task.auto_pretrain=false", "task.pretrain_recipe=pretrain_small",
                                        *TINY, empty))
