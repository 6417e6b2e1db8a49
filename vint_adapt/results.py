"""Collect sweep outputs into one tidy table, and the paper-style summaries of it.

``python -m vint_adapt.results <dir or table.csv> [...] [--out results/table.csv] [--plot] [--notebook]``

Every directory given is searched for job folders: a folder holding Hydra's ``.hydra/`` or a
``summary.json`` (a sweep's ``multirun/<time>/<n>/``, a single run's ``outputs/<task>/<time>/``). Hidden
folders (``.cache``, ``.submitit``) are not searched and a job folder's own sub-folders are not searched
either. A job folder without a readable ``summary.json`` (crashed, killed or still running) is skipped with
a :class:`JobSkippedWarning` naming it; ``task=collect`` jobs are skipped silently (no metrics).

A ``task=evaluate`` job of a trained checkpoint counts as that training job evaluated again: its row
carries the training job's metadata, and per model and town only the evaluation with the most episodes is
kept (so a 50-episode re-evaluation replaces the 10 episodes a run did at its end).

One row per evaluated model (:data:`COLUMNS`): what was trained (task, goal, adapter, init, frozen parts, LoRA), on how
much data (``data_hours`` = the requested ``data.hours`` from the job's ``resolved_config.yaml``, empty
meaning "all"; ``train_hours`` = what the subset actually held, whole trajectories), the closed-loop
evaluation (empty cells when the job ran without ``task.evaluate_after``), time and parameter counts.

``family`` is the row of the paper's adaptation table (Scratch, ViNT-FE, ViNT, ...) and ``method`` a
readable label of the job that also names the goal modality (``"ViNT (pretrained) + GPS adapter"``).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import warnings
from collections import defaultdict
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

from vint_adapt.atomic import atomic_write, save_figure
from vint_adapt.evaluation.metrics import LANE_KEYS, STEADY_AGGREGATES
from vint_adapt.records import portable_path, read_record

REPO = Path(__file__).resolve().parent.parent
NOTEBOOK = REPO / "notebooks" / "analysis.ipynb"
DEFAULT_CSV = Path("results") / "table.csv"
PLOT_NAME = "success_vs_data.png"

# the training-data options a row shows, by their ``data.*`` names (:func:`data_options`), with their words in
# a recipe's short description (:func:`recipe_tag`); a new augmentation or goal option is one entry here
DATA_OPTIONS = {"colour_jitter": "jitter", "mirror": "mirror", "history_dropout": "history dropout",
                "cross_drive": "cross-drive goals", "lateral_shift": "lateral shift",
                "heading_shift": "heading shift"}
# settings of those options with columns of their own, named in a recipe only where the option is on and the
# setting is not its default: {column: (how a recipe writes it, the options it belongs to)}
DATA_SETTINGS = {"lateral_shift_recovery_s": ("return {} s", ("lateral_shift", "heading_shift"))}
# the distance head on the training run's validation split (runs made before these were logged: empty)
DISTANCE_KEYS = ("dist_mae", "dist_spearman", "dist_negative_auc")
COLUMNS = (
    "job_dir", "model", "method", "family", "kind", "task", "goal", "adapter", "init", "backbone", "freeze",
    "lora", "lr", "adapter_lr", "adapter_only_steps", *DATA_OPTIONS, *DATA_SETTINGS, "train_env", "data_hours",
    "data_fraction", "pool_hours", "train_hours", "train_trajectories", "seed", "eval_town", "camera", "goal_pace",
    "goal_lead_s", "goal_window_s", "command_rule", "waypoint_ensemble", "waypoint_ensemble_decay", "controller",
    "episodes", "success", "in_lane", "collision_rate", "offroad_rate", "timeout_rate", "arrival_rate", "progress",
    "centre_in_lane", "lane_kept_rate", *STEADY_AGGREGATES,
    *LANE_KEYS, "val_total_loss", *DISTANCE_KEYS, "train_seconds", "global_steps", "trainable_params",
    "total_params",
)
# what an evaluation was made in besides its town: the camera the town was seen through, the goal pace and the
# goal's lead [s]. Evaluations written before these existed were top-down, with goals 1.5 s ahead at cruise pace.
DOMAIN_DEFAULTS = {"camera": "topdown", "goal_pace": "cruise", "goal_lead_s": 1.5}
# the window [s] ahead that position and routing goals were drawn from in training, for models that did not
# write theirs down (the default until session 15, which moved the position goals nearer)
LEGACY_GOAL_WINDOW = {"position": (1.25, 1.75), "routing": (1.25, 1.75)}
# model files of session 15 saved only the options given on the command line ({} for the defaults), and all
# of them were trained after the position default moved to 0.75-1.25 s (commit b5121b2); later files save
# the resolved options
SESSION15_DEFAULT_WINDOW = {"position": (0.75, 1.25), "routing": (1.25, 1.75)}
# the evaluation's figures, as summary.json names them (rows of runs evaluated before a figure existed: empty)
EVAL_METRICS = ("success", "in_lane", "collision_rate", "offroad_rate", "timeout_rate", "arrival_rate", "progress",
                "centre_in_lane", "lane_kept_rate", *STEADY_AGGREGATES, *LANE_KEYS)
NUMERIC = {
    "lr", "adapter_lr", "adapter_only_steps", *DATA_OPTIONS, *DATA_SETTINGS, "data_hours", "data_fraction",
    "pool_hours", "train_hours", "train_trajectories", "seed", "goal_lead_s", "waypoint_ensemble",
    "waypoint_ensemble_decay", "episodes", *EVAL_METRICS,
    "val_total_loss", "train_seconds", "global_steps", "trainable_params", "total_params", *DISTANCE_KEYS,
}
INTEGER = {"adapter_only_steps", "waypoint_ensemble", "train_trajectories", "seed", "episodes", "global_steps",
           "trainable_params", "total_params"}

# goal modality (task-spec name) -> (column label of the paper table, short label in method names)
GOAL_LABELS = {"image": ("Images", "images"), "position": ("Positions", "GPS"), "routing": ("Routing", "routing")}
GOAL_TITLES = {"image": "Image goals", "position": "Position (GPS) goals", "routing": "Routing-command goals"}
ADAPTER_LABELS = {"gps": "GPS adapter", "command": "routing adapter"}
PAPER_COLUMNS = ("Images success", "Images in-lane", "Positions success", "Routing success")
FAMILY_ORDER = ("Scratch", "ViNT-FE", "ViNT", "ViNT (adapter first)", "ViNT + LoRA", "ViNT (frozen backbone)")


class JobSkippedWarning(UserWarning):
    """A job folder was found but has no usable ``summary.json``."""


# ------------------------------------------------------------------------------------------- finding jobs
def find_job_dirs(roots: Iterable[str | Path]) -> list[Path]:
    """Job folders under ``roots`` (each root may itself be a job folder), sorted, without duplicates."""
    found: set[Path] = set()
    for root in roots:
        root = Path(root)
        if not root.is_dir():
            raise FileNotFoundError(f"no such directory: {root}")
        for folder, subdirs, files in os.walk(root):
            here = Path(folder)
            if ".hydra" in subdirs or "summary.json" in files:
                found.add(here.resolve())
                subdirs[:] = []  # a job's own folders (eval/, checkpoints/, csv/ ...) hold no jobs
            else:
                subdirs[:] = sorted(d for d in subdirs if not d.startswith("."))
    return sorted(found, key=_natural_key)


def _natural_key(path: Path) -> tuple:
    """Sort ``.../2`` before ``.../10``."""
    return tuple((0, int(p), "") if p.isdigit() else (1, 0, p) for p in path.parts)


def _load_config(job: Path) -> dict[str, Any]:
    """The job's resolved configuration (``resolved_config.yaml``, else Hydra's ``.hydra/config.yaml``)."""
    from omegaconf import OmegaConf

    for name in ("resolved_config.yaml", ".hydra/config.yaml"):
        path = job / name
        if path.is_file():
            try:
                return OmegaConf.to_container(OmegaConf.load(path), resolve=False)  # type: ignore[return-value]
            except Exception as err:  # an unreadable config only costs the config columns
                warnings.warn(f"{job}: unreadable {name} ({err})", JobSkippedWarning, stacklevel=3)
    return {}


def _get(tree: dict[str, Any], dotted: str, default: Any = None) -> Any:
    node: Any = tree
    for key in dotted.split("."):
        if not isinstance(node, dict) or key not in node:
            return default
        node = node[key]
    return node


# ------------------------------------------------------------------------------------------------ labels
def method_family(init: str | None, freeze: Sequence[str], lora: bool, task: str | None = None,
                  adapter_only_steps: int = 0) -> str:
    """The paper-table row of a job: Scratch, ViNT-FE, ViNT, ViNT + LoRA, ViNT (frozen backbone), ...

    A whole-model run that trained its goal adapter alone first (``optim.adapter_only_steps``) is
    ``ViNT (adapter first)``.
    """
    if task == "pretrain":
        return "Pretraining"
    if init == "scratch":
        return "Scratch"
    if lora:
        return "ViNT + LoRA"
    frozen = set(freeze)
    if "backbone" in frozen:
        return "ViNT (frozen backbone)"
    if {"obs_encoder", "goal_encoder"} <= frozen or frozen == {"obs_encoder"}:
        return "ViNT-FE"
    if frozen:
        return "ViNT (frozen " + "+".join(sorted(frozen)) + ")"
    return "ViNT (adapter first)" if adapter_only_steps else "ViNT"


def method_label(family: str, goal: str | None, adapter: str | None) -> str:
    """A readable label of a job, naming the goal modality: ``"Scratch (GPS)"``, ``"ViNT + LoRA"`` ..."""
    if family in ("Scratch", "Pretraining"):
        short = GOAL_LABELS.get(goal or "", (None, goal or "?"))[1]
        return f"{family} ({short})"
    base = "ViNT (pretrained)" if family == "ViNT" else family
    if adapter and adapter != "image":
        return f"{base} + {ADAPTER_LABELS.get(adapter, adapter + ' adapter')}"
    if goal and goal != "image":
        return f"{base} ({GOAL_LABELS.get(goal, (None, goal))[1]})"
    return base


# ------------------------------------------------------------------------------------------------- rows
REFERENCE_POLICIES = {"oracle": "Oracle", "straight": "Straight", "autopilot": "Autopilot"}


def record_row(job: Path, record: dict[str, Any]) -> dict[str, Any]:
    """The table row of a run that wrote a ``record.json``: its method as its recipe declared it.

    An evaluation of a trained model takes the model's training record (``model.*``) for what was trained and
    its own ``eval.*`` figures; a reference policy is named after the policy.
    """
    kind = record.get("run.kind")
    trained = record if kind == "train" else {key[len("model."):]: value for key, value in record.items()
                                               if key.startswith("model.")}

    def setting(key: str) -> Any:
        return trained.get(f"config.{key}")

    if trained:
        family, method = setting("task.family"), setting("task.label")
        towns = setting("data.towns") or []
        own_model = job / "model.pt" if kind == "train" else None
        model = str(own_model.resolve()) if own_model is not None and own_model.is_file() else (
            record.get("eval.checkpoint") or trained.get("train.model_path"))
        training = {
            "task": setting("task.name"), "goal": setting("task.goal"), "adapter": trained.get("train.adapter"),
            # the pretrained checkpoint a row adapted; a pretraining row's is the one it made
            # (a continued pretraining's own start is in its record, not here)
            "init": setting("task.init"), "backbone": model if family == "Pretraining" else trained.get(
                "train.backbone"),
            "freeze": "+".join(setting("task.freeze") or []), "lora": bool(setting("lora.enabled")),
            "lr": setting("optim.lr"), "adapter_lr": setting("optim.adapter_lr"),
            "adapter_only_steps": setting("optim.adapter_only_steps"), **data_options(setting),
            "train_env": "+".join(map(str, towns)) if towns else setting("env.name"),
            "data_hours": setting("data.hours"), "data_fraction": setting("data.fraction"),
            "pool_hours": setting("data.pool_hours"), "train_hours": trained.get("train.train_hours"),
            "train_trajectories": trained.get("train.train_trajectories"), "seed": setting("seed"),
            "val_total_loss": trained.get("train.metrics.val_total_loss"),
            **{key: trained.get(f"train.metrics.val/{key}") for key in DISTANCE_KEYS},
            **{key: trained.get(f"train.{key}") for key in
               ("train_seconds", "global_steps", "trainable_params", "total_params")},
        }
    else:  # a reference policy, or a model whose training left no record
        policy = record.get("config.policy")
        family = method = REFERENCE_POLICIES.get(policy) or f"Checkpoint ({record.get('eval.task')})"
        model = record.get("eval.checkpoint")
        training = {"task": record.get("eval.task"), "goal": record.get("eval.goal"), "freeze": "", "lora": False}
    evaluated = record.get("eval.town") is not None
    goal_options = (_options(record, "eval.goal_options.") or _options(trained, "train.goal_options.")
                    or _options(trained, "config.task.goal_options."))
    training["goal_window_s"] = goal_window(training.get("goal"), goal_options, model,
                                            lambda key: setting(f"data.{key}"))
    training["command_rule"] = command_rule(training.get("goal"), goal_options, model)
    # the controller's temporal ensembling (evaluations made before it existed tracked the newest prediction)
    ensemble = (record.get("config.eval.waypoint_ensemble") or 1) if evaluated else None
    # kind: what the row describes, a trained model (also when a later evaluation job measured it) or a policy
    row = {"job_dir": str(job), "model": model, "method": method, "family": family,
           "kind": "train" if trained else kind, **training,
           "eval_town": record.get("eval.town"), "episodes": record.get("eval.episodes"),
           "camera": record.get("eval.camera") if evaluated else None,
           "goal_pace": record.get("config.eval.goal_pace") if evaluated else None,
           "goal_lead_s": _goal_lead(record.get("eval.goal_lead_s"), record.get("config.eval.goal_horizon_s"))
           if evaluated else None,
           "waypoint_ensemble": ensemble,
           "waypoint_ensemble_decay": record.get("config.eval.waypoint_ensemble_decay")
           if (ensemble or 1) > 1 else None,
           "controller": controller_changes(record) if evaluated else None,
           **{key: record.get(f"eval.{key}") for key in EVAL_METRICS}}
    return {key: row.get(key) for key in COLUMNS}


def controller_changes(record: dict[str, Any]) -> str | None:
    """The evaluation's controller settings other than their defaults, ``"name=value, ..."`` (None: all defaults).

    The temporal ensembling has columns of its own and is left out; settings a record does not hold (evaluations
    made before them) count as their defaults."""
    from dataclasses import fields

    from vint_adapt.evaluation.controller import ControllerConfig

    settings = {f.name: (record.get(f"config.eval.{f.name}", f.default), f.default) for f in fields(ControllerConfig)
                if not f.name.startswith("waypoint_ensemble")}
    return ", ".join(f"{name}={value}" for name, (value, default) in settings.items() if value != default) or None


def job_row(job: Path) -> dict[str, Any] | None:
    """The table row of one job folder; None (with a warning) when it has no usable ``summary.json``.

    A run with a ``record.json`` gives :func:`record_row`. Runs made before records existed (sessions 2-7)
    have none; their method is reconstructed from their settings by the rules of :func:`method_family`.
    """
    job = Path(job)
    record = read_record(job)
    if record is not None:
        return record_row(job, record)
    path = job / "summary.json"
    if not path.is_file():
        warnings.warn(f"skipping {job}: no summary.json (the job crashed, was killed or is still running)",
                      JobSkippedWarning, stacklevel=2)
        return None
    try:
        summary = json.loads(path.read_text())
        if not isinstance(summary, dict):
            raise ValueError("not a JSON object")
    except (OSError, ValueError) as err:
        warnings.warn(f"skipping {job}: unreadable summary.json ({err})", JobSkippedWarning, stacklevel=2)
        return None
    if summary.get("task") == "collect":
        return None
    cfg = _load_config(job)
    evaluation = summary.get("evaluation") or {}
    kind = "train" if "global_steps" in summary else "evaluate"
    if kind == "train":
        task, goal, adapter = summary.get("task"), summary.get("goal"), summary.get("adapter")
        freeze = list(summary.get("freeze") or [])
        lora = bool(summary.get("lora"))
        init = _get(cfg, "task.init")
        adapter_only_steps = _get(cfg, "optim.adapter_only_steps", 0) or 0  # 0 for runs made before the option
        family = method_family(init, freeze, lora, task, adapter_only_steps)
        method = method_label(family, goal, adapter)
    else:  # task=evaluate: a sanity policy or a trained checkpoint
        trained = _training_row_of(evaluation.get("checkpoint"))
        if trained is not None:  # a re-evaluation: the training job's row with these evaluation figures
            trained.update(job_dir=str(job), eval_town=evaluation.get("town"), episodes=evaluation.get("episodes"),
                           **evaluation_domain(evaluation), **{key: evaluation.get(key) for key in EVAL_METRICS})
            return trained
        task, goal, adapter, freeze, lora, init = evaluation.get("task"), evaluation.get("goal"), None, [], False, None
        policy = evaluation.get("policy") or _get(cfg, "policy")
        family = str(policy).capitalize() if policy in ("oracle", "straight", "autopilot") else f"Checkpoint ({task})"
        method = family
    metrics = summary.get("metrics") or {}
    env, towns = _get(cfg, "env"), _get(cfg, "data.towns") or []
    data = {  # what the training used (an evaluation job's own data settings mean nothing)
        "train_env": "+".join(map(str, towns)) if towns else (env.get("name") if isinstance(env, dict) else env),
        "data_hours": _get(cfg, "data.hours"), "data_fraction": _get(cfg, "data.fraction"),
        "pool_hours": _get(cfg, "data.pool_hours"), "lr": _get(cfg, "optim.lr"),
        "adapter_lr": _get(cfg, "optim.adapter_lr"),
        "adapter_only_steps": adapter_only_steps,
        **data_options(lambda key: _get(cfg, key)),
    } if kind == "train" else {}
    model = _model_of(job, summary, evaluation)
    if kind == "train":  # the pretrained checkpoint a row adapted; a pretraining row's is the one it made
        data["backbone"] = model if family == "Pretraining" else (
            _get(cfg, "backbone.checkpoint") if init == "pretrained" else None)
    row: dict[str, Any] = {
        "job_dir": str(job), "model": model, "method": method, "family": family, "kind": kind, "task": task,
        "goal": goal, "goal_window_s": goal_window(goal, _get(cfg, "task.goal_options"), model,
                                                     lambda key: _get(cfg, f"data.{key}")),
        "command_rule": command_rule(goal, _get(cfg, "task.goal_options"), model), "adapter": adapter,
        "init": init, "freeze": "+".join(freeze), "lora": lora, **data,
        "train_hours": summary.get("train_hours"), "train_trajectories": summary.get("train_trajectories"),
        "seed": summary.get("seed", _get(cfg, "seed")),
        "eval_town": evaluation.get("town"), "episodes": evaluation.get("episodes"),
        **(evaluation_domain(evaluation) if evaluation else {}),
        **{key: evaluation.get(key) for key in EVAL_METRICS},
        "val_total_loss": metrics.get("val_total_loss"), "train_seconds": summary.get("train_seconds"),
        "global_steps": summary.get("global_steps"), "trainable_params": summary.get("trainable_params"),
        "total_params": summary.get("total_params"),
    }
    return {key: row.get(key) for key in COLUMNS}


def data_options(setting: Callable[[str], Any]) -> dict[str, Any]:
    """The :data:`DATA_OPTIONS` and :data:`DATA_SETTINGS` of a run, from ``setting("data.<name>")``; a run made
    before an option existed ran at its default (:class:`~vint_adapt.config.DataConfig`'s), as
    ``task.skip_done`` also reads it."""
    values = {key: setting(f"data.{key}") for key in (*DATA_OPTIONS, *DATA_SETTINGS)}
    return {key: _default_setting(key) if value is None else value for key, value in values.items()}


def evaluation_domain(evaluation: dict[str, Any]) -> dict[str, Any]:
    """``camera``, ``goal_pace`` and ``goal_lead_s`` of an evaluation summary (:data:`DOMAIN_DEFAULTS` for
    older ones; before ``goal_lead_s`` was written, the lead was ``eval.goal_horizon_s``)."""
    settings = evaluation.get("settings") or {}
    return {"camera": evaluation.get("camera") or DOMAIN_DEFAULTS["camera"],
            "goal_pace": settings.get("goal_pace") or DOMAIN_DEFAULTS["goal_pace"],
            "goal_lead_s": _goal_lead(evaluation.get("goal_lead_s"), settings.get("goal_horizon_s"))}


def _goal_lead(written: Any, setting: Any) -> float:
    """The goal's lead of an evaluation: as written, else its ``eval.goal_horizon_s``, else the old 1.5 s."""
    for value in (written, setting):
        if value is not None:
            return float(value)
    return DOMAIN_DEFAULTS["goal_lead_s"]


def _options(record: dict[str, Any], prefix: str) -> dict[str, Any]:
    """The entries of a flattened record under ``prefix``, with the prefix cut off."""
    return {key[len(prefix):]: value for key, value in record.items() if key.startswith(prefix)}


def image_action_window(data: Callable[[str], Any]) -> str:
    """``"0.25-2.25"``: the goals [s ahead] whose image-goal samples trained the actions (the official mask,
    ``min_action_distance < distance < max_action_distance`` waypoint steps), from a run's ``data.*`` settings
    (``data(key)``; a missing one takes its :class:`~vint_adapt.data.sampling.GoalSampling` default)."""
    from vint_adapt.data.sampling import GoalSampling
    from vint_adapt.sim.collect import FPS

    def value(key: str) -> int:
        given = data(key)
        return int(getattr(GoalSampling, key) if given is None else given)

    seconds = value("waypoint_spacing") / FPS
    lowest, highest = value("min_action_distance") + 1, value("max_action_distance") - 1
    return f"{lowest * seconds:g}-{highest * seconds:g}"


def goal_window(goal: str | None, options: dict[str, Any] | None, model: str | None,
                data: Callable[[str], Any] | None = None) -> str | None:
    """``"0.5-1"``: the window [s] a row's goals were drawn from in training.

    Positions and routing: from ``options`` (the goal task's options as a run recorded them) when they hold the
    window, else from the model file (which has saved them since session 15), else :data:`LEGACY_GOAL_WINDOW`.
    Images: the goals that trained the actions (:func:`image_action_window` of ``data``, the run's ``data.*``
    settings). None without a goal.
    """
    if goal == "image":
        return image_action_window(data or (lambda key: None))
    window_keys = {"min_horizon_s", "max_horizon_s"}
    options, defaults = dict(options or {}), LEGACY_GOAL_WINDOW
    if not window_keys <= options.keys():
        saved = saved_goal_options(model)
        if saved is not None:
            options = {**saved, **options}
            defaults = SESSION15_DEFAULT_WINDOW  # the file knew options, but saved only those given
    if window_keys <= options.keys():
        return f"{float(options['min_horizon_s']):g}-{float(options['max_horizon_s']):g}"
    default = defaults.get(goal or "")
    return f"{default[0]:g}-{default[1]:g}" if default else None


def saved_goal_options(model: str | None) -> dict[str, Any] | None:
    """The goal options a model file saved (None: no readable model file, or it saved none). The goal window
    and the command rule of a row both ask, and the file holds the whole model: it is read once per version."""
    if not model or not Path(model).is_file():
        return None
    return _goal_options_of(str(model), Path(model).stat().st_mtime_ns)


@lru_cache(maxsize=64)
def _goal_options_of(model: str, mtime_ns: int) -> dict[str, Any] | None:
    from vint_adapt.checkpoint import CheckpointError, load_checkpoint

    try:
        return load_checkpoint(model).get("goal_options")
    except CheckpointError:  # not a readable model file
        return None


def command_rule(goal: str | None, options: dict[str, Any] | None, model: str | None) -> str | None:
    """How a routing row's commands were labelled (``tasks.routing``: ``lateral``, the paper's, or
    ``heading``); None for other goals. From the recorded goal options, else the model file's (read only when
    nothing was recorded); runs made before the rule existed are ``lateral``."""
    if goal != "routing":
        return None
    options = dict(options or {}) or dict(saved_goal_options(model) or {})
    return str(options.get("rule") or "lateral")


def _model_of(job: Path, summary: dict[str, Any], evaluation: dict[str, Any]) -> str | None:
    """The model a row describes: the job's own ``model.pt`` (right even after the folder was moved), else
    the path its summary recorded."""
    own = job / "model.pt"
    if own.is_file():
        return str(own.resolve())
    return summary.get("model_path") or evaluation.get("checkpoint")


def _training_row_of(checkpoint: Any) -> dict[str, Any] | None:
    """The row of the training job that wrote ``checkpoint`` (its run folder or its ``model.pt``), if found."""
    if not checkpoint:
        return None
    path = Path(str(checkpoint))
    run_dir = path if path.is_dir() else path.parent
    try:
        summary = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(summary, dict) or "global_steps" not in summary:
        return None
    return job_row(run_dir)


def collect_rows(roots: Iterable[str | Path]) -> list[dict[str, Any]]:
    """One row per evaluated model and town found under ``roots`` (see the module docstring); a root that is
    a ``.csv`` table this module wrote contributes its rows as they are (the committed tables of earlier
    sessions, whose job folders are gone, combine with each other and with new jobs).

    A ``task=evaluate`` job of a trained checkpoint (e.g. a re-evaluation with more episodes) takes the
    training job's row; when the same model was evaluated in the same town and domain (camera, goal pace, lead)
    with the same controller (its temporal ensembling and other settings, ``controller``) more than once, the
    evaluation with the most episodes is kept.
    """
    roots = [Path(root) for root in roots]
    tables, folders = [r for r in roots if r.suffix == ".csv"], [r for r in roots if r.suffix != ".csv"]
    for table in tables:
        if not table.is_file():
            raise FileNotFoundError(f"no such table: {table}")
    rows = [row for row in (job_row(job) for job in find_job_dirs(folders)) if row is not None]
    rows += [row for table in tables for row in read_csv(table)]
    best: dict[tuple, dict[str, Any]] = {}
    order: list[tuple] = []
    for index, row in enumerate(rows):
        key = (_model_key(row["model"]), row["eval_town"], row.get("camera"), row.get("goal_pace"),
               row.get("goal_lead_s"), row.get("waypoint_ensemble") or 1, row.get("waypoint_ensemble_decay"),
               row.get("controller") or None) if row.get("model") and row.get("kind") == "train" else ("row", index)
        if key not in best:
            order.append(key)
            best[key] = row
        elif (row["episodes"] or 0) > (best[key]["episodes"] or 0):
            best[key] = row
    kept = [best[key] for key in order]
    evaluated = {_model_key(r["model"]) for r in kept if r["model"] and r["eval_town"] is not None}
    # a training job that did not evaluate itself is represented by its evaluations, when there are any
    return [r for r in kept if r["eval_town"] is not None or not r["model"] or _model_key(r["model"]) not in evaluated]


def _model_key(model: str) -> str:
    try:
        return str(Path(model).resolve())
    except OSError:
        return str(model)


# ------------------------------------------------------------------------------------------------ CSV
def _cell(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


PATH_COLUMNS = ("job_dir", "model", "backbone")


def write_csv(rows: Sequence[dict[str, Any]], path: str | Path) -> Path:
    """Write ``rows`` with the :data:`COLUMNS` header (missing values as empty cells, paths inside the working
    directory relative to it); returns the path."""
    path = Path(path)
    with atomic_write(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(COLUMNS), extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            values = {key: portable_path(row.get(key)) if key in PATH_COLUMNS else row.get(key) for key in COLUMNS}
            writer.writerow({key: _cell(value) for key, value in values.items()})
    return path


def _parse(key: str, text: str) -> Any:
    if text == "":
        return None
    if key == "lora":
        return text.lower() == "true"
    if key in NUMERIC:
        try:
            number = float(text)
        except ValueError:
            return text
        return int(number) if key in INTEGER and number.is_integer() else number
    return text


def read_csv(path: str | Path) -> list[dict[str, Any]]:
    """Rows of a table written by :func:`write_csv`, numbers parsed back and empty cells as None."""
    with open(path, newline="") as handle:
        return [{key: _parse(key, value or "") for key, value in row.items()} for row in csv.DictReader(handle)]


# ----------------------------------------------------------------------------------------- summaries
def data_size(row: dict[str, Any]) -> float | None:
    """The data size of a row in hours: the requested ``data.hours``, else the hours actually trained on."""
    return row.get("data_hours") if row.get("data_hours") is not None else row.get("train_hours")


def _family_sort_key(family: str) -> tuple:
    base, _, tag = family.partition(" [")
    return (FAMILY_ORDER.index(base), tag) if base in FAMILY_ORDER else (len(FAMILY_ORDER), family)


def backbone_tag(backbone: str | None) -> str | None:
    """A short name of a pretrained checkpoint: its run folder for a ``model.pt``, else the file's stem."""
    if not backbone:
        return None
    path = Path(str(backbone))
    return path.parent.name if path.name == "model.pt" and path.parent.name else path.stem


def _short_number(value: float) -> str:
    """``5e-4`` for 0.0005, ``2.5e-4`` for 0.00025, ``0.5`` for 0.5: how recipes write their numbers."""
    if value == 0 or 1e-2 <= abs(float(value)) < 1e3:
        return f"{float(value):g}"
    mantissa, exponent = f"{float(value):.1e}".split("e")
    return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"


def recipe_tag(row: dict[str, Any]) -> str | None:
    """A row's adaptation recipe in short: ``"lr 3e-3"``, ``"lr 1e-4, adapter lr 1e-3"``, ``"..., jitter 0.5"``."""
    if row.get("lr") is None:
        return None
    parts = [f"lr {_short_number(row['lr'])}"]
    if row.get("goal_window_s"):
        parts.append(f"trained on goals {row['goal_window_s']} s ahead")
    if row.get("command_rule") not in (None, "lateral"):
        parts.append(f"commands by {row['command_rule']}")
    if row.get("adapter_lr") is not None and row["adapter_lr"] != row["lr"]:
        parts.append(f"adapter lr {_short_number(row['adapter_lr'])}")
    parts += [f"{words} {_short_number(row[key])}" for key, words in DATA_OPTIONS.items() if row.get(key)]
    parts += [words.format(_short_number(row[key])) for key, (words, options) in DATA_SETTINGS.items()
              if row.get(key) is not None and row[key] != _default_setting(key) and any(row.get(o) for o in options)]
    return ", ".join(parts)


def _default_setting(key: str) -> Any:
    """``data.<key>``'s default (:class:`~vint_adapt.config.DataConfig`'s)."""
    from vint_adapt.config import DataConfig

    return getattr(DataConfig, key)


def domain_tag(row: dict[str, Any]) -> str:
    """``"topdown, cruise goals 1.5 s ahead"``: the camera, goal pace and goal lead a row was driven with."""
    camera = row.get("camera") or DOMAIN_DEFAULTS["camera"]
    lead = _goal_lead(row.get("goal_lead_s"), None)
    return f"{camera}, {row.get('goal_pace') or DOMAIN_DEFAULTS['goal_pace']} goals {lead:g} s ahead"


def family_keys(rows: Sequence[dict[str, Any]]) -> Callable[[dict[str, Any]], str]:
    """How tables and curves name a row's method family, so that they never average different set-ups.

    The family alone where that is unambiguous, else tagged: ``ViNT [pretrain]`` when ``rows`` adapt more than
    one pretrained backbone, ``[forward, route goals 1 s ahead]`` (:func:`domain_tag`) when evaluations of one
    goal modality were made in more than one domain, ``ViNT (frozen backbone) [lr 3e-3]`` when a family (on
    one backbone) holds more than one :func:`recipe_tag`, all as
    ``[pretrain, topdown, cruise goals 1.5 s ahead, lr 3e-3]``.
    """
    several_backbones = len({backbone_tag(r.get("backbone")) for r in rows if r.get("backbone")}) > 1
    # goal modalities are given at leads of their own, so domains are compared within one modality
    domains: dict[Any, set[str]] = defaultdict(set)
    for row in rows:
        if row.get("success") is not None:
            domains[row.get("goal")].add(domain_tag(row))
    recipes: dict[tuple[str, str | None], set[str | None]] = defaultdict(set)
    for row in rows:
        recipes[(row["family"], backbone_tag(row.get("backbone")))].add(recipe_tag(row))

    def key(row: dict[str, Any]) -> str:
        backbone, recipe = backbone_tag(row.get("backbone")), recipe_tag(row)
        tags = [backbone] if several_backbones and backbone else []
        if row.get("success") is not None and len(domains[row.get("goal")]) > 1:
            tags.append(domain_tag(row))
        if recipe and len(recipes[(row["family"], backbone)]) > 1:
            tags.append(recipe)
        return f"{row['family']} [{', '.join(tags)}]" if tags else row["family"]

    return key


def _longest_budget(frame: "pd.DataFrame", keys: list[str]) -> "pd.DataFrame":
    """The rows of each ``keys`` group trained for the most steps (``global_steps``; rows without it are kept):
    a shorter run at the same data size is another recipe, not a repeat to average."""
    longest = frame.groupby(keys, dropna=False)["global_steps"].transform("max")
    return frame[longest.isna() | frame["global_steps"].isna() | (frame["global_steps"] == longest)]


def _at_full_scale(frame: "pd.DataFrame", keys: list[str]) -> "pd.DataFrame":
    """The rows of each ``keys`` group at its largest data size (``size``; a group without sizes keeps all),
    and among those the longest-trained (:func:`_longest_budget`)."""
    largest = frame.groupby(keys, dropna=False)["size"].transform("max")
    return _longest_budget(frame[largest.isna() | (frame["size"] == largest)], keys)


def _evaluated_frame(rows: Sequence[dict[str, Any]], town: str | None) -> "pd.DataFrame":
    """The evaluated training rows of ``town`` as a DataFrame with their ``method`` (:func:`family_keys`) and
    data ``size`` (:func:`data_size`)."""
    import pandas as pd

    evaluated = _evaluated_in(rows, town)
    family_of = family_keys(evaluated)
    frame = pd.DataFrame(evaluated, columns=list(COLUMNS))
    frame["method"] = [family_of(r) for r in evaluated]
    frame["size"] = pd.to_numeric(pd.Series([data_size(r) for r in evaluated], dtype=object), errors="coerce")
    for column in ("success", "in_lane", "global_steps"):
        frame[column] = pd.to_numeric(frame[column], errors="coerce")
    return frame


def _plain(value: Any) -> Any:
    """A pandas cell as a plain Python value (NaN as None)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    return value.item() if hasattr(value, "item") else value


def evaluation_town(rows: Sequence[dict[str, Any]]) -> str | None:
    """The town most evaluated training jobs were evaluated in (the study's held-out town)."""
    towns = [r.get("eval_town") for r in rows
             if r.get("kind", "train") == "train" and r.get("success") is not None and r.get("eval_town")]
    return max(sorted(set(towns)), key=towns.count) if towns else None


def _evaluated_in(rows: Sequence[dict[str, Any]], town: str | None) -> list[dict[str, Any]]:
    """The evaluated training rows of one town (default :func:`evaluation_town`): towns are never mixed."""
    town = town or evaluation_town(rows)
    return [r for r in rows if r.get("kind", "train") == "train" and r.get("success") is not None
            and r.get("eval_town") == town]


def paper_table(rows: Sequence[dict[str, Any]], town: str | None = None) -> list[dict[str, Any]]:
    """The paper's adaptation table: one row per method family, columns :data:`PAPER_COLUMNS`.

    Only evaluations in ``town`` count (default: the town most jobs were evaluated in). Rows of different
    backbones or recipes are rows of their own, named by :func:`family_keys` (e.g. ``ViNT [pretrain]``,
    ``ViNT (frozen backbone) [lr 3e-3]``).

    Each cell is the mean over the evaluated jobs of that family and goal modality **at the largest data
    size** the family was trained with for that modality, and among those at the largest training budget
    (``global_steps``; seeds and repeated jobs are averaged, shorter runs are not repeats), so a sweep over
    data sizes reports its full-data point, as the paper does. ``<column> hours`` gives that size and
    ``<column> n`` the number of jobs averaged. Families without any evaluated job are left out.
    """
    frame = _evaluated_frame(rows, town)
    frame = _at_full_scale(frame[frame["goal"].isin(list(GOAL_LABELS))], ["method", "goal"])
    cells = frame.groupby(["method", "goal"]).agg(success=("success", "mean"), in_lane=("in_lane", "mean"),
                                                   hours=("size", "max"), n=("success", "size"))
    table: dict[str, dict[str, Any]] = {}
    for (family, goal), cell in cells.iterrows():
        label = GOAL_LABELS[goal][0]
        entry = table.setdefault(family, {"method": family, **{c: None for c in PAPER_COLUMNS}})
        entry[f"{label} success"] = _plain(cell["success"])
        if goal == "image":
            entry["Images in-lane"] = _plain(cell["in_lane"])
        entry[f"{label} hours"] = _plain(cell["hours"])
        entry[f"{label} n"] = int(cell["n"])
    return [table[f] for f in sorted(table, key=_family_sort_key)]


def markdown_table(rows: Sequence[dict[str, Any]], columns: Sequence[str] | None = None, digits: int = 3) -> str:
    """``rows`` as a GitHub-markdown table (numbers rounded to ``digits``, missing values as ``–``)."""
    columns = list(columns or (rows[0].keys() if rows else []))

    def fmt(value: Any) -> str:
        if value is None:
            return "–"
        if isinstance(value, float):
            return f"{value:.{digits}f}"
        return str(value)

    lines = ["| " + " | ".join(columns) + " |", "|" + "|".join("---" for _ in columns) + "|"]
    lines += ["| " + " | ".join(fmt(row.get(c)) for c in columns) + " |" for row in rows]
    return "\n".join(lines)


def success_curves(rows: Sequence[dict[str, Any]], town: str | None = None
                   ) -> dict[str, dict[str, list[tuple[float, float, float, int]]]]:
    """goal -> family -> sorted ``(data size h, mean success, std over seeds, n)`` points of the jobs
    evaluated in ``town`` (default: the town most jobs were evaluated in), at each size the longest-trained
    runs only, as in :func:`paper_table`. Pretraining rows are left out:
    they used no target-town data, so they are no point on a curve over it (the paper table lists them)."""
    frame = _evaluated_frame(rows, town)
    frame = frame[frame["size"].notna() & (frame["family"] != "Pretraining")].assign(goal=frame["goal"].fillna("?"))
    frame = _longest_budget(frame, ["goal", "method", "size"])
    points = frame.groupby(["goal", "method", "size"])["success"].agg(["mean", lambda v: v.std(ddof=0), "size"])
    curves: dict[str, dict[str, list[tuple[float, float, float, int]]]] = defaultdict(dict)
    for (goal, family, size), (mean, std, n) in points.iterrows():  # sorted by size within each group
        curves[goal].setdefault(family, []).append((float(size), float(mean), float(std), int(n)))
    return dict(curves)


def plot_success_vs_data(rows: Sequence[dict[str, Any]], path: str | Path) -> Path:
    """Success vs. data size, one panel per goal modality and one line per method family; saves a PNG.

    Points are means over seeds with the standard deviation as error bars; the x axis is logarithmic when
    the sizes span more than a factor of 10.
    """
    from matplotlib.figure import Figure  # no pyplot: no global state, no display backend needed

    curves = success_curves(rows)
    goals = [g for g in GOAL_LABELS if g in curves] + sorted(g for g in curves if g not in GOAL_LABELS)
    families = sorted({f for by_family in curves.values() for f in by_family}, key=_family_sort_key)
    columns = 2 if len(families) > 6 else 1  # one legend for every panel, below them: long recipe names
    fig = Figure(figsize=(4.2 * max(1, len(goals)), 3.6 + 0.22 * -(-len(families) // columns)), layout="constrained")
    axes = fig.subplots(1, max(1, len(goals)), squeeze=False)[0]
    # one style per family in every panel: 10 colours, then the same colours with other markers
    styles = {f: (f"C{i % 10}", "os^D"[i // 10 % 4]) for i, f in enumerate(families)}
    for ax, goal in zip(axes, goals or [None]):
        if goal is None:
            ax.text(0.5, 0.5, "no evaluated jobs", ha="center", va="center", transform=ax.transAxes)
            continue
        sizes = []
        for family in sorted(curves[goal], key=_family_sort_key):
            curve = curves[goal][family]
            xs, ys, errs = [p[0] for p in curve], [p[1] for p in curve], [p[2] for p in curve]
            sizes += xs
            color, marker = styles[family]
            ax.errorbar(xs, ys, yerr=errs, marker=marker, capsize=3, label=family, color=color)
        if sizes and min(sizes) > 0 and max(sizes) / min(sizes) > 10:
            ax.set_xscale("log")
        ax.set_title(GOAL_TITLES.get(goal, f"{goal} goals"))
        ax.set_xlabel("target-town data [h]")
        ax.set_ylabel("success")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    handles = {}  # a family's line, from the first panel that draws it (its style is the same in every panel)
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, handle)
    if handles:  # sized to the figure, not to a panel: the panels keep their width
        fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncols=columns, fontsize="small")
    return save_figure(fig, path, dpi=120)


# ------------------------------------------------------------------------------------------- notebook
def execute_notebook(csv_path: str | Path, out: str | Path | None = None, notebook: str | Path = NOTEBOOK,
                     timeout: int = 300) -> Path:
    """Execute the analysis notebook on ``csv_path`` (nbclient) and save the executed copy; returns its path.

    The copy goes to ``out`` (default: ``analysis.ipynb`` next to the CSV); the notebook writes its plot next
    to the CSV.
    """
    import nbformat
    from nbclient import NotebookClient

    csv_path = Path(csv_path).resolve()
    out = Path(out) if out is not None else csv_path.parent / Path(notebook).name
    nb = nbformat.read(notebook, as_version=4)
    previous = os.environ.get("RESULTS_CSV")
    os.environ["RESULTS_CSV"] = str(csv_path)  # the kernel inherits the environment
    try:
        NotebookClient(nb, timeout=timeout, kernel_name="python3",
                       resources={"metadata": {"path": str(csv_path.parent)}}).execute()
    finally:
        if previous is None:
            os.environ.pop("RESULTS_CSV", None)
        else:
            os.environ["RESULTS_CSV"] = previous
    _drop_machine_paths(nb, [csv_path.parent, REPO])
    out.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, out)
    return out


def _drop_machine_paths(nb: Any, folders: Sequence[Path]) -> None:
    """Make the executed notebook's printed outputs name files relative to ``folders`` (the CSV's, then the
    repository): a committed copy holds no absolute path of the machine it ran on."""
    prefixes = [f"{folder}{os.sep}" for folder in folders]
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            if isinstance(output.get("text"), str):
                for prefix in prefixes:
                    output["text"] = output["text"].replace(prefix, "")


# ------------------------------------------------------------------------------------------------- CLI
def main(argv: Sequence[str] | None = None) -> int:
    """``python -m vint_adapt.results``: collect job folders into a CSV (and optionally plot / notebook)."""
    parser = argparse.ArgumentParser(
        prog="python -m vint_adapt.results",
        description="Collect sweep / run directories (job folders with summary.json) into one CSV table.",
    )
    parser.add_argument("dirs", nargs="+", help="sweep directories, run directories or any tree holding them, "
                        "or tables this command wrote (.csv), whose rows are combined with the rest")
    parser.add_argument("--out", default=str(DEFAULT_CSV), help=f"CSV to write (default {DEFAULT_CSV})")
    parser.add_argument("--plot", action="store_true", help=f"also write {PLOT_NAME} next to the CSV")
    parser.add_argument("--notebook", action="store_true",
                        help="also execute notebooks/analysis.ipynb on the CSV (copy saved next to it)")
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", JobSkippedWarning)
            rows = collect_rows(args.dirs)
    except FileNotFoundError as err:
        parser.error(str(err))
    for warning in caught:
        print(f"[vint_adapt] warning: {warning.message}", file=sys.stderr)
    out = write_csv(rows, args.out)
    evaluated = sum(1 for r in rows if r.get("success") is not None)
    print(f"[vint_adapt] {len(rows)} jobs ({evaluated} evaluated) -> {out}")
    table = paper_table(rows)
    if table:
        print(markdown_table(table, ["method", *PAPER_COLUMNS]))
    if args.plot:
        print(f"[vint_adapt] plot -> {plot_success_vs_data(rows, out.parent / PLOT_NAME)}")
    if args.notebook:
        print(f"[vint_adapt] executed notebook -> {execute_notebook(out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
