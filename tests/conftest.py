"""Shared fixtures: a tiny ViNT configuration and a tiny pretrained backbone made through the real CLI."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch

# Under pytest-xdist (`-n 2`) each worker and the CLI runs it starts compute on one thread: two workers with two
# OpenMP threads each would spin against each other on a 2-core box.
if "PYTEST_XDIST_WORKER" in os.environ:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    torch.set_num_threads(int(os.environ["OMP_NUM_THREADS"]))
os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
os.environ.setdefault("WANDB_MODE", "offline")

REPO = Path(__file__).resolve().parent.parent

# A ViNT small enough for CPU tests: the real EfficientNet encoders, one context frame, one attention layer.
TINY = [
    "backbone.context_size=1",
    "backbone.len_traj_pred=3",
    "backbone.mha_num_attention_heads=2",
    "backbone.mha_num_attention_layers=1",
    "data.batch_size=4",
    "data.pool_hours=0.02",
    "trainer.max_epochs=1",
    "trainer.limit_train_batches=2",
    "trainer.limit_val_batches=1",
    "trainer.log_every_n_steps=1",
    "trainer.enable_progress_bar=false",
    "logger.wandb=false",
    "task.evaluate_after=false",
]


def run_cli(*overrides: str, cwd: Path, check: bool = True, timeout: int = 600) -> subprocess.CompletedProcess:
    """Run ``python -m vint_adapt`` with ``overrides`` in ``cwd``; fail with its output when ``check``."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.run(
        [sys.executable, "-m", "vint_adapt", *overrides], cwd=cwd, capture_output=True, text=True,
        timeout=timeout, env=env,
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"vint_adapt {' '.join(overrides)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}")
    return proc


@contextlib.contextmanager
def hydra_context():
    """Hydra initialised on ``conf/`` for the block (code that composes further configs runs inside it);
    yields ``compose(*overrides)``."""
    from hydra import compose, initialize_config_dir

    from vint_adapt.config import register_configs

    register_configs()
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base="1.3"):
        yield lambda *overrides: compose(config_name="config", overrides=list(overrides))


def compose_config(*overrides: str):
    """The root config as Hydra composes it for ``python -m vint_adapt <overrides>`` (no job is run)."""
    with hydra_context() as compose:
        return compose(*overrides)


@pytest.fixture
def no_mha_fastpath():
    """Disable torch's fused attention fast path for one test, restoring the global switch afterwards."""
    previous = torch.backends.mha.get_fastpath_enabled()
    torch.backends.mha.set_fastpath_enabled(False)
    yield
    torch.backends.mha.set_fastpath_enabled(previous)


@pytest.fixture(scope="session")
def workspace(tmp_path_factory) -> Path:
    """A working directory whose .cache holds the tiny datasets shared by the CLI tests."""
    return tmp_path_factory.mktemp("ws")


# What the session fixtures keep in the workspace for every test module: the tiny datasets and tiny_backbone's run
SESSION_WORKSPACE_ENTRIES = {".cache", "pretrain_run"}


@pytest.fixture(scope="module", autouse=True)
def tidy_workspace(workspace: Path):
    """Remove the runs a test module wrote into the shared workspace once the module is done.

    Each tiny run keeps ViNT-sized checkpoints (~0.3 GB); kept for the whole session they filled CI's disk.
    Modules never read each other's runs (pytest-xdist's loadfile may put them on different workers)."""
    before = set(os.listdir(workspace))
    yield
    for name in set(os.listdir(workspace)) - before - SESSION_WORKSPACE_ENTRIES:
        path = workspace / name
        shutil.rmtree(path) if path.is_dir() else path.unlink()


@pytest.fixture(scope="session")
def tiny_backbone(workspace: Path) -> Path:
    """A tiny ViNT 'pretrained' for 2 steps by ``task=pretrain`` (the shipped recipe: window groups) on two of
    its generated source towns (model.pt path)."""
    run_dir = workspace / "pretrain_run"
    # seed 1: a different random init from the scratch runs (seed 0) of the tests
    run_cli("task=pretrain", *TINY, "data.towns=[generated:0-1]", "seed=1", f"hydra.run.dir={run_dir}",
            f"paths.cache_dir={workspace / '.cache'}", cwd=workspace)
    path = run_dir / "model.pt"
    assert path.is_file()
    return path
