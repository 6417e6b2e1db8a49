"""The study as configs: every job of every ``conf/experiment/*.yaml`` composes and validates, and one runs."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest
from hydra.core.hydra_config import HydraConfig
from omegaconf import OmegaConf

from tests.conftest import REPO, hydra_context, run_cli
from vint_adapt.config import validate

EXPERIMENTS = sorted(p.stem for p in (REPO / "conf" / "experiment").glob("*.yaml"))


def _sweep_jobs(params: dict) -> list[list[str]]:
    """The overrides of every job Hydra's basic sweeper makes from ``hydra.sweeper.params`` (cartesian product)."""
    axes = [[f"{key}={value}" for value in str(values).split(",")] for key, values in params.items()]
    return [list(job) for job in itertools.product(*axes)] if axes else [[]]


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_job_of_the_experiment_composes_into_its_own_relative_folder(name: str, tmp_path: Path) -> None:
    with hydra_context() as _:
        from hydra import compose

        base = compose(config_name="config", overrides=[f"+experiment={name}"], return_hydra_config=True)
        params = base.hydra.sweeper.params
        jobs = _sweep_jobs(OmegaConf.to_container(params) if params is not None else {})
        folders = []
        for overrides in jobs:
            cfg = compose(config_name="config", overrides=[f"+experiment={name}", *overrides,
                                                           f"paths.cache_dir={tmp_path}"], return_hydra_config=True)
            HydraConfig.instance().set_config(cfg)
            sweep = OmegaConf.to_container(cfg.hydra.sweep, resolve=True)
            folders.append(Path(sweep["dir"]) / sweep["subdir"])
            job = OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"])
            validate(job)
            if job.task.kind == "evaluate" and job.policy == "checkpoint":
                assert job.checkpoint, f"{name} {overrides}: an evaluation with no checkpoint"
    assert all(not folder.is_absolute() and str(folder).startswith("outputs/") for folder in folders), folders
    assert len(set(folders)) == len(folders), f"{name}: two jobs write the same folder: {folders}"


def test_an_experiment_runs_as_a_multirun(workspace: Path, tmp_path: Path) -> None:
    """``-m +experiment=<name>`` runs the sweep its file declares, each job in the folder it names."""
    sweep = tmp_path / "sweep"
    run_cli("-m", "+experiment=s6_val_references", "eval.episodes=1", "eval.max_steps=8", "eval.pictures=false",
            f"hydra.sweep.dir={sweep}", cwd=workspace)
    for policy in ("oracle", "autopilot"):
        summary = json.loads((sweep / policy / "summary.json").read_text())
        assert summary["evaluation"]["town"] == "val" and summary["evaluation"]["episodes"] == 1


TRAINING_RECIPES = sorted(p.stem for p in (REPO / "conf" / "task").glob("*.yaml")
                          if "kind: train" in p.read_text() or "defaults:" in p.read_text())


@pytest.mark.parametrize("recipe", TRAINING_RECIPES)
def test_every_training_recipe_declares_what_its_runs_are(recipe: str) -> None:
    """Tables name a run by its recipe's declared family and label; with LoRA added, the LoRA family."""
    from tests.conftest import compose_config

    cfg = compose_config(f"task={recipe}", "paths.cache_dir=unused")
    assert cfg.task.kind == "train" and cfg.task.family and cfg.task.label, recipe
    assert "${" not in OmegaConf.to_container(cfg.task, resolve=True)["label"]
    lora = compose_config(f"task={recipe}", "finetune=lora", "paths.cache_dir=unused")
    assert lora.task.family == "ViNT + LoRA" and lora.lora.enabled
