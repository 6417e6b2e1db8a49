"""Training survives what users do to it: DDP on CPU, a diverging loss, sub-sampled data."""

from __future__ import annotations

import csv

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from tests.conftest import TINY, run_cli
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.datasets import hours_of, subsample


def _without(*prefixes: str) -> list[str]:
    return [o for o in TINY if not o.startswith(prefixes)]


def test_two_process_cpu_ddp(workspace: Path, tiny_backbone: Path) -> None:
    run_dir = workspace / "ddp_run"
    proc = run_cli(
        "task=frozen_encoder", *TINY, "trainer.accelerator=cpu", "trainer.devices=2", "trainer.strategy=ddp",
        f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={run_dir}",
        cwd=workspace,
    )
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["global_steps"] == 2
    assert "distributed_backend=gloo" in proc.stdout + proc.stderr or "DDP" in proc.stdout + proc.stderr
    assert (run_dir / "model.pt").is_file()


def test_non_finite_loss_stops_with_a_clear_message_and_keeps_the_last_checkpoint(workspace: Path) -> None:
    run_dir = workspace / "diverging"
    proc = run_cli(
        "task=image_finetune", "task.init=scratch", *_without("trainer.max_epochs", "trainer.limit_train_batches"),
        "trainer.max_epochs=3", "trainer.limit_train_batches=1", "optim.lr=1e30",
        f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={run_dir}", cwd=workspace, check=False,
    )
    assert proc.returncode != 0
    assert "non-finite training loss" in proc.stderr
    last = run_dir / "checkpoints" / "last.ckpt"
    assert f"Last good checkpoint: {last}" in proc.stderr
    assert torch.load(last, weights_only=False)["global_step"] >= 1
    assert not (run_dir / "model.pt").exists()


def _trajectory(name: str, frames: int) -> Trajectory:
    return Trajectory(name, np.zeros((frames, 2, 2, 3), np.uint8), np.zeros((frames, 2)), np.zeros(frames), 2.0, 4.0)


def test_subsample_by_hours_keeps_whole_trajectories_and_nests() -> None:
    trajs = [_trajectory(f"t{i}", 240) for i in range(10)]  # 1 min each
    small, large = subsample(trajs, 3 / 60, None, seed=0), subsample(trajs, 6 / 60, None, seed=0)
    assert len(small) == 3 and len(large) == 6
    assert [t.name for t in large[:3]] == [t.name for t in small]  # nested subsets for sweeps
    assert hours_of(large) == pytest.approx(0.1)
    assert len(subsample(trajs, None, 0.5, seed=0)) == 5
    with pytest.raises(ValueError, match="data.hours=1 asks for more driving"):
        subsample(trajs, 1.0, None, seed=0)


def test_feature_cache_trains_like_the_image_path(workspace: Path, tiny_backbone: Path) -> None:
    """A frozen observation encoder read from the feature cache gives the same run as running it."""
    models, losses = {}, {}
    for flag in ("true", "false"):
        run_dir = workspace / f"fe_cache_{flag}"
        proc = run_cli("task=frozen_encoder", *TINY, f"data.feature_cache={flag}", f"backbone.checkpoint={tiny_backbone}",
                       f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={run_dir}", cwd=workspace)
        assert ("training steps skip the encoder" in proc.stdout) == (flag == "true")
        # messages go through logging into the job log, Lightning's once each, without its tips
        job_log = next(run_dir.glob("*.log")).read_text()  # Hydra's job log
        assert "parameters trainable" in job_log and "GPU available" in job_log
        assert proc.stdout.count("GPU available") == 1 and "Tip:" not in proc.stdout
        models[flag] = torch.load(run_dir / "model.pt", weights_only=True)["state_dict"]
        with (run_dir / "csv" / "metrics.csv").open() as fh:
            losses[flag] = [float(r["train/total_loss_step"]) for r in csv.DictReader(fh) if r.get("train/total_loss_step")]
    assert len(losses["true"]) == 2
    np.testing.assert_allclose(losses["true"], losses["false"], rtol=1e-5)
    # the cache batches frames differently from a training step, so features differ by float rounding; AdamW's
    # first steps normalise each gradient entry, which turns rounding noise in near-zero entries into up to a
    # fraction of the learning rate (1e-4 here; up to 2 lr in the worst case): the weights agree to lr / 2 (measured:
    # lr / 3.5 on the generated-town backbone), where a wrong feature path moves them by several lr
    for key, value in models["false"].items():
        torch.testing.assert_close(models["true"][key], value, rtol=1e-4, atol=5e-5, msg=key)
    assert any(p.name.startswith("frame_features_") for p in (workspace / ".cache" / "features").iterdir())


def test_last_checkpoint_follows_every_validation_even_without_improvement(workspace: Path, tiny_backbone: Path) -> None:
    """Frozen encoders (BN in eval mode) and lr 0: the validation loss is the same every epoch, so "best" never
    improves after the first; last.ckpt must still hold the last epoch (Lightning 2.6's save_last alone
    would leave it at the first)."""
    run_dir = workspace / "no_improvement"
    run_cli("task=frozen_encoder", *_without("trainer.max_epochs"), "trainer.max_epochs=3", "optim.lr=0",
            f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}",
            f"hydra.run.dir={run_dir}", cwd=workspace)
    checkpoints = run_dir / "checkpoints"
    assert torch.load(checkpoints / "last.ckpt", weights_only=False)["global_step"] == 6
    (best,) = checkpoints.glob("best-*.ckpt")
    assert best.name == "best-epoch=0-step=2.ckpt"
    assert sorted(p.name for p in checkpoints.iterdir()) == [best.name, "last.ckpt"]
