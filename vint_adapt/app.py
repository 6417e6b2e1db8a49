"""Dispatch a composed configuration to its job: collect, train (+ evaluate) or evaluate."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from vint_adapt.atomic import write_json
from vint_adapt.config import Config, validate

log = logging.getLogger(__name__)


def run_dir() -> Path:
    """This job's Hydra output directory."""
    return Path(HydraConfig.get().runtime.output_dir)


def run(cfg: DictConfig) -> dict[str, Any]:
    """Run ``cfg.task`` and return its summary (also written as JSON into the run directory)."""
    validate(cfg)
    out = run_dir()
    if cfg.task.kind == "collect":  # the dataset folder has its own lock; the run folder holds no outputs
        summary = collect(cfg)
        write_json(out / "summary.json", summary)
        return summary
    from vint_adapt.run_folder import hold_run_dir

    with hold_run_dir(out):
        done = finished_run(cfg, out) if cfg.task.skip_done else None
        if done is not None:
            log.info("task.skip_done: %s already holds this run, finished; its summary stands", out)
            return done
        summary = run_in_folder(cfg, out)
        write_json(out / "summary.json", summary)
        if cfg.task.kind in ("train", "evaluate"):
            from vint_adapt.records import write_record

            write_record(out, OmegaConf.to_container(cfg, resolve=True), summary)  # the results tables read it
    return summary


# settings that do not change what a run computes: a finished run matches a re-run that differs only in them
HOW_NOT_WHAT = ("task.resume", "task.skip_done", "task.overwrite", "paths.", "logger.", "trainer.enable_progress_bar")


def finished_run(cfg: DictConfig, out: Path) -> dict[str, Any] | None:
    """The summary of the finished run ``out`` holds when its record's configuration is ``cfg``'s (up to
    :data:`HOW_NOT_WHAT`; a setting newer than the run matches at its schema default); None when the folder holds no finished run; a RunFolderError naming the settings
    that differ when it holds another one."""
    import json

    from vint_adapt.records import flatten, read_record
    from vint_adapt.run_folder import RunFolderError

    record = read_record(out)
    if record is None or not (out / "summary.json").is_file():
        return None
    current = flatten(OmegaConf.to_container(cfg, resolve=True), "config.")
    recorded = {key: value for key, value in record.items() if key.startswith("config.")}
    # a run made before a setting existed ran with its default: a setting it lacks matches at the schema default
    stored = flatten(OmegaConf.to_container(OmegaConf.structured(Config)), "config.") | recorded
    differ = sorted(key[len("config."):] for key in set(current) | set(stored)
                    if current.get(key) != stored.get(key) and not key[len("config."):].startswith(HOW_NOT_WHAT))
    if differ:
        there = lambda key: f"{stored.get(key)!r}{'' if key in recorded else ', its default,'} there"  # noqa: E731
        shown = ", ".join(f"{key} ({there('config.' + key)}, {current.get('config.' + key)!r} now)"
                          for key in differ[:6])
        raise RunFolderError(f"task.skip_done: {out} holds a finished run of other settings: {shown}"
                             f"{' ...' if len(differ) > 6 else ''}; write this run elsewhere (hydra.run.dir=) or "
                             "replace that one with task.overwrite=true")
    return json.loads((out / "summary.json").read_text())


def run_in_folder(cfg: DictConfig, out: Path) -> dict[str, Any]:
    """A train, evaluate, topomap or simclr job in its (held) run folder; returns its summary."""
    if cfg.task.kind == "train":
        from vint_adapt.train import run_training

        summary = run_training(cfg, out)
        if cfg.task.evaluate_after:
            summary["evaluation"] = evaluate(cfg, checkpoint=summary["model_path"])
    elif cfg.task.kind == "simclr":  # claims its folder itself, as training does (it resumes alike)
        from vint_adapt.training.simclr import run_simclr

        summary = run_simclr(cfg, out)
    else:
        from vint_adapt.run_folder import claim_run_dir

        claim_run_dir(out, overwrite=cfg.task.overwrite)  # (a training run claims its folder in run_training)
        if cfg.task.kind == "topomap":
            from vint_adapt.navigation.topomap import topomap_from_config

            summary = topomap_from_config(cfg, out)
        else:
            summary = {"evaluation": evaluate(cfg, checkpoint=cfg.checkpoint)}
    return summary


def collect(cfg: DictConfig) -> dict[str, Any]:
    """``task=collect``: drive ``data.hours`` in ``env`` into the shared dataset cache (or ``data.root``)."""
    from vint_adapt.datasets import ensure_town_dataset
    from vint_adapt.sim.collect import collect_dataset
    from vint_adapt.sim.towns import resolve_town_config

    town = resolve_town_config(OmegaConf.to_container(cfg.env, resolve=True))
    hours = cfg.data.hours if cfg.data.hours is not None else cfg.data.pool_hours
    if cfg.data.root:
        root = collect_dataset(town, Path(cfg.data.root), hours=hours, seed=cfg.data.collect_seed)
    else:
        root = ensure_town_dataset(cfg.paths.cache_dir, town, hours, cfg.data.collect_seed)
    log.info("dataset ready: %s", root)
    return {"task": "collect", "town": town.name, "hours": hours, "dataset": str(root)}


def evaluate(cfg: DictConfig, checkpoint: str | None) -> dict[str, Any]:
    """Closed-loop evaluation of ``checkpoint`` (or the ``policy`` sanity policy) in ``env``."""
    from vint_adapt.evaluation.runner import evaluate_from_config

    return evaluate_from_config(cfg, checkpoint=checkpoint, out_dir=run_dir() / "eval")
