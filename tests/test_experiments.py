"""The study as configs: every job of every ``conf/experiment/*.yaml`` composes and validates, and one runs;
the jobs carry the settings their sessions ran, and every checkpoint a job reads is written by an earlier one."""

from __future__ import annotations

import itertools
import json
import re
from collections import Counter
from pathlib import Path
from typing import Any, Iterator

import pytest
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from tests.conftest import REPO, hydra_context, run_cli
from vint_adapt.config import validate

EXPERIMENTS = sorted(p.stem for p in (REPO / "conf" / "experiment").glob("*.yaml"))
REPRODUCE = REPO / "scripts" / "reproduce.sh"


def _sweep_jobs(params: dict) -> list[list[str]]:
    """The overrides of every job Hydra's basic sweeper makes from ``hydra.sweeper.params`` (cartesian product)."""
    axes = [[f"{key}={value}" for value in str(values).split(",")] for key, values in params.items()]
    return [list(job) for job in itertools.product(*axes)] if axes else [[]]


def _experiment_jobs(name: str, cache_dir: Path) -> Iterator[tuple[list[str], Path, DictConfig]]:
    """Each job of experiment ``name`` (inside :func:`hydra_context`): its sweep overrides, its folder and its
    config without ``hydra``, while the Hydra config is that job's (so its interpolations resolve as it runs)."""
    from hydra import compose

    base = compose(config_name="config", overrides=[f"+experiment={name}"], return_hydra_config=True)
    params = base.hydra.sweeper.params
    for overrides in _sweep_jobs(OmegaConf.to_container(params) if params is not None else {}):
        cfg = compose(config_name="config", overrides=[f"+experiment={name}", *overrides,
                                                       f"paths.cache_dir={cache_dir}"], return_hydra_config=True)
        HydraConfig.instance().set_config(cfg)
        sweep = OmegaConf.to_container(cfg.hydra.sweep, resolve=True)
        job = OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"])
        yield overrides, Path(sweep["dir"]) / sweep["subdir"], job


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_job_of_the_experiment_composes_into_its_own_relative_folder(name: str, tmp_path: Path) -> None:
    folders = []
    with hydra_context() as _:
        for overrides, folder, job in _experiment_jobs(name, tmp_path):
            folders.append(folder)
            validate(job)
            if job.task.kind == "evaluate" and job.policy == "checkpoint":
                assert job.checkpoint, f"{name} {overrides}: an evaluation with no checkpoint"
    assert all(not folder.is_absolute() and str(folder).startswith("outputs/") for folder in folders), folders
    assert len(set(folders)) == len(folders), f"{name}: two jobs write the same folder: {folders}"


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> dict[str, tuple[str, dict[str, Any]]]:
    """Every job of every experiment: its folder -> (experiment, its resolved config)."""
    jobs: dict[str, tuple[str, dict[str, Any]]] = {}
    with hydra_context():
        for name in EXPERIMENTS:
            for _overrides, folder, job in _experiment_jobs(name, tmp_path_factory.mktemp("cache")):
                assert str(folder) not in jobs, f"{name} and {jobs[str(folder)][0]} both write {folder}"
                jobs[str(folder)] = (name, OmegaConf.to_container(job, resolve=True))
    return jobs


EXPERIMENT_LINE = re.compile(r"^\"\$PY\" -m vint_adapt -m \+experiment=(\S+)(?: backbone\.checkpoint=\S+)?$")
SHIP_LINE = re.compile(r"^bash (results/\S+/ship\.sh)$")


def _reproduce_steps() -> list[str]:
    """scripts/reproduce.sh's steps in its order: each experiment it runs as it is, or from another starting
    backbone (``backbone.checkpoint=``, e.g. a file restored from git history), by name, and each backbone its
    ship scripts export into vint_adapt/weights as ``ship:<name>``; a line with other overrides runs a variant into
    a folder of its own."""
    steps = []
    for line in REPRODUCE.read_text().splitlines():
        if match := EXPERIMENT_LINE.match(line):
            steps.append(match[1])
        elif match := SHIP_LINE.match(line):
            steps += [f"ship:{name}" for name in re.findall(r"--name (\S+)", (REPO / match[1]).read_text())]
    return steps


def _get(job: dict[str, Any], dotted: str) -> Any:
    for key in dotted.split("."):
        job = job[key]
    return job


PLAIN, JITTERED = "outputs/study2/pretrain/model.pt", "outputs/study4/pretrain_cj/model.pt"
FROZEN_GPS = {"task.name": "gps_adapt", "task.freeze": ["backbone"], "optim.lr": 1e-3, "data.hours": 0.02,
              "data.pool_hours": 0.1, "env.name": "target", "trainer.max_steps": 4000, "eval.episodes": 50}
# a few jobs of sessions 2-5 and the settings reproduce.sh gave them when it held them as shell commands
SESSION_JOBS = {
    "outputs/study3/gps_frozen_4000steps_s0": {**FROZEN_GPS, "seed": 0, "backbone.checkpoint": PLAIN},
    "outputs/study3/gps_frozen_4000steps_s1": {**FROZEN_GPS, "seed": 1, "backbone.checkpoint": PLAIN},
    "outputs/study4/gps_frozen_cj_4000steps_s0": {**FROZEN_GPS, "seed": 0, "backbone.checkpoint": JITTERED},
    "outputs/study5/gps_frozen_4000steps_s2": {**FROZEN_GPS, "seed": 2, "backbone.checkpoint": PLAIN},
    "outputs/study2/gps_frozen_0.06h_s0": {**FROZEN_GPS, "data.hours": 0.06, "trainer.max_steps": 800,
                                           "eval.episodes": 10, "seed": 0, "backbone.checkpoint": PLAIN},
    "outputs/study2/scratch_gps_0.02h_s2": {"task.name": "scratch", "task.goal": "position", "adapter.name": "gps",
                                            "task.init": "scratch", "backbone.checkpoint": None, "seed": 2,
                                            "trainer.max_steps": 800, "eval.episodes": 10},
    "outputs/study2_short/image_finetune": {"task.name": "image_finetune", "trainer.max_epochs": 8,
                                            "trainer.max_steps": -1, "eval.episodes": 10, "backbone.checkpoint": PLAIN},
    "outputs/study5/gps_lpft_cj_s0": {"task.name": "gps_adapt", "optim.lr": 2e-4, "optim.adapter_lr": 3e-3,
                                      "optim.adapter_only_steps": 400, "task.freeze": [], "data.hours": 0.02,
                                      "backbone.checkpoint": JITTERED, "eval.episodes": 50},
    "outputs/study5/gps_frozen_lr3e-3_1traj_s2": {"task.freeze": ["backbone"], "optim.lr": 3e-3, "data.hours": 0.01,
                                                  "seed": 2, "trainer.max_steps": 800},
    "outputs/study4/seeds/scratch_command_s1": {"task.goal": "routing", "adapter.name": "command", "seed": 1,
                                                "eval.episodes": 50},
    "outputs/study4/pretrain_cj": {"task.name": "pretrain", "data.colour_jitter": 1.0, "data.pool_hours": 0.2,
                                   "trainer.max_epochs": 6},
    "outputs/study3/eval50/gps_frozen_0.06h_s0": {"task.kind": "evaluate", "env.name": "test", "eval.episodes": 50,
                                                  "checkpoint": "outputs/study2/gps_frozen_0.06h_s0"},
    "outputs/study4/eval/pretrain_image": {"task.kind": "evaluate", "env.name": "test", "eval.episodes": 30,
                                           "checkpoint": "outputs/study2/pretrain"},
}


def test_the_sessions_2_to_5_jobs_carry_the_settings_they_ran_with(study) -> None:
    sessions = [folder for folder in study if re.match(r"outputs/study[2-5]", folder)]
    assert len(sessions) == 88, "reproduce.sh held 88 jobs of sessions 2-5"
    for folder, expected in SESSION_JOBS.items():
        job = study[folder][1]
        assert {key: _get(job, key) for key in expected} == expected, folder
    # the equal-compute rows are exactly the 4,000-step jobs
    assert {f for f in sessions if _get(study[f][1], "trainer.max_steps") == 4000} == {
        f for f in SESSION_JOBS if SESSION_JOBS[f].get("trainer.max_steps") == 4000}
    assert sorted(f for f in sessions if f.startswith("outputs/study3/eval50/")) == sorted(
        f"outputs/study3/eval50/{Path(f).name}" for f in sessions
        if re.fullmatch(r"outputs/study2/\w+_0\.0[26]h_s\d", f)), "session 3 re-evaluates every model of session 2"


def test_every_checkpoint_a_job_reads_is_written_by_an_experiment_reproduce_runs_before_it(study) -> None:
    steps = _reproduce_steps()
    order = [step for step in steps if not step.startswith("ship:")]
    assert [name for name, count in Counter(order).items() if count > 1] == [], "an experiment runs twice"
    assert set(order) <= set(EXPERIMENTS), set(order) - set(EXPERIMENTS)
    assert {name for name in EXPERIMENTS if re.match(r"s[2-6]_", name)} <= set(order), "a study block is not run"
    for folder, (name, job) in study.items():
        paths = [job["checkpoint"]] if job["task"]["kind"] == "evaluate" and job["policy"] == "checkpoint" else []
        if job["task"]["kind"] == "train" and job["task"]["init"] == "pretrained" and job["backbone"]["checkpoint"]:
            paths.append(job["backbone"]["checkpoint"])
        if job["task"]["kind"] == "train" and str(job["backbone"].get("encoder_init")).startswith("file:"):
            paths.append(job["backbone"]["encoder_init"].removeprefix("file:"))
        for path in map(Path, paths):
            if path.parent == Path("vint_adapt/weights"):
                if (REPO / path).is_file():
                    continue  # the shipped backbone, committed with the code
                # a backbone shipped once and since replaced: its ship script, run earlier, exports it again
                writer = f"ship:{path.stem}"
                assert writer in steps, f"{name} ({folder}) reads {path}, which no ship script writes"
            else:
                source = str(path.parent if path.name in ("model.pt", "encoder.pt") else path)
                assert source in study, f"{name} ({folder}) reads {path}, which no experiment writes"
                writer = study[source][0]
            if name in order:
                assert writer in steps and steps.index(writer) < steps.index(name), \
                    f"reproduce.sh runs {name} (reads {path}) before {writer} (writes it)"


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
