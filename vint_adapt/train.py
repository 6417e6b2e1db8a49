"""The training job behind every training recipe (pretrain, image_finetune, frozen_encoder, scratch, ...)."""

from __future__ import annotations

import hashlib
import json
import logging
import shutil
import time
from pathlib import Path
from typing import Any

import lightning.pytorch as pl
import numpy as np
import torch
from lightning.pytorch.callbacks import LearningRateMonitor, ModelCheckpoint, Timer
from lightning.pytorch.loggers import CSVLogger
from lightning.pytorch.utilities import rank_zero_only
from omegaconf import DictConfig, OmegaConf

from vint_adapt.atomic import atomic_write, remove_temporaries, write_json, write_text
from vint_adapt.checkpoint import CheckpointError
from vint_adapt.data.sampling import SamplingConfig, TrainingVariation
from vint_adapt.datasets import hours_of, load_run_data, run_camera
from vint_adapt.model.vint import GOAL_ADAPTER_MODULES, ViNT
from vint_adapt.registry import get_task, make_task
from vint_adapt.run_folder import LAST_CHECKPOINT, claim_run_dir
from vint_adapt.training.build import (
    architecture,
    build_vint,
    count_parameters,
    freeze,
    load_weights,
    save_model,
    save_trained_parts,
)
from vint_adapt.training.datamodule import ViNTDataModule
from vint_adapt.training.module import ViNTModule

log = logging.getLogger(__name__)

MODEL_FILE = "model.pt"
TRAINED_PARTS_FILE = "trained_parts.pt"


def goal_task(cfg: DictConfig) -> Any:
    """The task spec of ``cfg.task.goal`` built with ``cfg.task.goal_options`` (:func:`make_task`)."""
    options = cfg.task.get("goal_options")
    return make_task(cfg.task.goal, OmegaConf.to_container(options, resolve=True) if options else {})


def pretrained_backbone(cfg: DictConfig) -> str:
    """The backbone file a ``task.init=pretrained`` run starts from.

    ``backbone.checkpoint`` when set; else the shipped backbone (:mod:`vint_adapt.backbones`) when the run's
    architecture is its own; otherwise the cached output of the ``pretrain`` recipe for this architecture,
    made now when ``task.auto_pretrain`` (else a message names the command that makes it).
    """
    if cfg.backbone.checkpoint:
        return str(cfg.backbone.checkpoint)
    from vint_adapt.backbones import shipped_backbone

    shipped = shipped_backbone(architecture(cfg.backbone))
    if shipped is not None:
        log.info("using the shipped pretrained backbone %s", shipped)
        return str(shipped)

    overrides = [f"task={cfg.task.pretrain_recipe}"] + [
        f"backbone.{key}={value}" for key, value in architecture(cfg.backbone).items()
    ]
    return recipe_output(cfg, overrides, MODEL_FILE, "a pretrained backbone", "backbone.checkpoint=<official "
                         "vint.pth or model.pt>")


def simclr_encoder(cfg: DictConfig) -> str:
    """The encoder file of ``backbone.encoder_init=simclr``: the cached output of ``task.simclr_recipe`` for this
    EfficientNet, made now when ``task.auto_pretrain``."""
    overrides = [f"task={cfg.task.simclr_recipe}", f"backbone.obs_encoder={cfg.backbone.obs_encoder}"]
    from vint_adapt.training.simclr import ENCODER_FILE

    return recipe_output(cfg, overrides, ENCODER_FILE, "a SimCLR encoder", "backbone.encoder_init=file:<encoder.pt>")


def recipe_output(cfg: DictConfig, overrides: list[str], filename: str, what: str, instead: str) -> str:
    """The file ``filename`` of the recipe run that ``overrides`` compose, cached in ``paths.cache_dir/backbones``
    under a hash of its settings; run now (resumable) when missing and ``task.auto_pretrain`` allows, else a
    FileNotFoundError naming the command and the ``instead`` setting."""
    from hydra import compose

    overrides = [*overrides, f"paths.cache_dir={cfg.paths.cache_dir}"]
    pre_cfg = compose(config_name="config", overrides=overrides)
    kind = "simclr" if pre_cfg.task.kind == "simclr" else "pretrain"
    out_dir = Path(cfg.paths.cache_dir) / "backbones" / f"{kind}-{pretrain_key(pre_cfg)}"
    path = out_dir / filename
    if path.is_file():
        log.info("using cached %s %s", what, path)
        return str(path)
    command = "python -m vint_adapt " + " ".join(overrides)
    if not cfg.task.auto_pretrain:
        raise FileNotFoundError(
            f"task '{cfg.task.name}' needs {what} and none is configured. Set {instead}, or make one with:\n"
            f"  {command}\n(or allow task.auto_pretrain=true to make it now into {out_dir})"
        )
    log.info("no %s configured: running its recipe now (%s); the result is cached in %s", what, command, out_dir)
    pre_cfg.task.resume = "auto"  # an on-demand run killed earlier continues from its last checkpoint
    if kind == "simclr":
        from vint_adapt.training.simclr import run_simclr

        return run_simclr(pre_cfg, out_dir)["encoder_path"]
    return run_training(pre_cfg, out_dir)["model_path"]


def pretrain_key(pre_cfg: DictConfig) -> str:
    """A short hash of everything that determines the pretrain recipe's result."""
    sections = ("backbone", "data", "optim", "trainer") + (("simclr",) if pre_cfg.task.kind == "simclr" else ())
    relevant = {k: OmegaConf.to_container(pre_cfg[k], resolve=True) for k in sections}
    relevant["env"] = OmegaConf.to_container(pre_cfg.env, resolve=True) if pre_cfg.env is not None else None
    relevant["seed"] = pre_cfg.seed
    relevant["backbone"].pop("fast", None)
    if relevant["backbone"].get("encoder_init") == "scratch":  # the default: keys made before it existed hold
        relevant["backbone"].pop("encoder_init")
    return hashlib.sha256(json.dumps(relevant, sort_keys=True, default=str).encode()).hexdigest()[:12]


def goal_spec(cfg: DictConfig) -> dict[str, Any]:
    """The goal adapter name and kwargs (``adapter.name``; null = the task spec's default adapter)."""
    name = cfg.adapter.name or get_task(cfg.task.goal).default_adapter
    return {"name": name, "kwargs": OmegaConf.to_container(cfg.adapter.kwargs, resolve=True)}


def build_run_model(cfg: DictConfig) -> tuple[torch.nn.Module, ViNT, dict[str, Any], str | None, bool]:
    """(trainable module, underlying ViNT, goal spec, base checkpoint, whether the goal adapter is new on that
    base) for a training run.

    The goal adapter is built into the model; from a pretrained backbone it takes the backbone's goal weights
    when the backbone holds the same adapter, and starts fresh (training in full under LoRA) otherwise.
    """
    spec = goal_spec(cfg)
    model = build_vint(architecture(cfg.backbone), spec)
    base, new_adapter = None, True
    if cfg.backbone.encoder_init != "scratch":  # task.init=scratch (validated): start the encoders elsewhere
        from vint_adapt.model.encoder_init import FILE_PREFIX, init_encoders

        init = cfg.backbone.encoder_init
        source = init[len(FILE_PREFIX):] if init.startswith(FILE_PREFIX) else simclr_encoder(cfg)
        log.info("encoders %s start from %s (backbone.encoder_init=%s)", init_encoders(model, source), source, init)
    if cfg.task.init == "pretrained":
        base = pretrained_backbone(cfg)
        missing, unexpected, goal_loaded = load_weights(model, base, strict=False, goal_adapter=spec["name"])
        new_adapter = not goal_loaded
        if missing:  # the file does not hold this model: training on would start most of it from random
            raise CheckpointError(f"{base} lacks {len(missing)} of this model's keys ({', '.join(missing[:4])}, ...); "
                                  "is it a file of another architecture (backbone.*)?")
        if unexpected:
            log.warning("loading %s: unexpected keys %s", base, unexpected)
    freeze(model, cfg.task.freeze)
    if cfg.backbone.fast:
        from vint_adapt.model.fast import optimize_for_speed

        optimize_for_speed(model)  # same keys and outputs; LoRA swaps the convs it adapts to its own class
    trainable: torch.nn.Module = model
    if cfg.lora.enabled:
        from vint_adapt.lora import apply_lora

        settings = OmegaConf.to_container(cfg.lora, resolve=True)
        settings.pop("enabled")
        if new_adapter:  # a new goal adapter always trains in full
            settings["modules_to_save"] = [*settings["modules_to_save"], *GOAL_ADAPTER_MODULES]
        trainable = apply_lora(model, **settings)
    return trainable, model, spec, base, bool(base) and new_adapter


def caches_obs_features(cfg: DictConfig, model: torch.nn.Module) -> bool:
    """Whether training reads the observation encoder's per-frame features from the feature cache (a frozen ViNT
    encoder, ``data.feature_cache`` on, no LoRA) instead of encoding each step's frames."""
    from vint_adapt.model.freezing import is_frozen

    # a GNM's encoder sees its frames stacked, never one at a time: nothing per frame to cache
    return bool(isinstance(model, ViNT) and is_frozen(model.obs_encoder) and cfg.data.feature_cache
                and not cfg.lora.enabled)


def check_lateral_shift(cfg: DictConfig, model: torch.nn.Module) -> None:
    """A clear error, before any data or features are prepared, when ``data.lateral_shift`` or
    ``data.heading_shift`` cannot reach the frames: cached encoder features look a context frame up by its row in
    a per-frame table, which a moved frame is not in (shared-frame batches key their frames by row and move)."""
    for option in ("lateral_shift", "heading_shift"):
        if cfg.data[option] and caches_obs_features(cfg, model):
            raise ValueError(f"data.{option} moves each item's frames, which the frozen encoder's cached features "
                             "(a frozen observation encoder) cannot follow: set data.feature_cache=false to move "
                             f"them through a frozen encoder, or set data.{option}=0")


def frozen_obs_features(
    cfg: DictConfig, model: ViNT, train: list, val: list
) -> tuple[torch.Tensor | None, tuple[list[int], list[int]] | None, int | None]:
    """With a frozen observation encoder, its per-frame features for every train and val frame.

    Read from (or written to) the on-disk feature cache, keyed on the encoder weights and the frames, so
    training steps never run the frozen EfficientNet. Returns ``(table [N, 1280], (train, val) row offsets,
    mirror offset)``, or Nones when the encoder trains (or LoRA wraps the model). With ``data.mirror`` the
    table also holds the features of the left-right flipped training frames, from the mirror offset on.
    """
    if not caches_obs_features(cfg, model):
        return None, None, None
    from vint_adapt.model.feature_cache import FrameFeatureCache

    cache = FrameFeatureCache(Path(cfg.paths.cache_dir) / "features", dtype=torch.float32)
    started = time.time()
    tables, offsets, row = [], ([], []), 0
    for split, trajectories in enumerate((train, val)):
        for traj in trajectories:
            offsets[split].append(row)
            tables.append(cache.get_or_compute(model.obs_encoder, traj.frames))
            row += len(traj)
    mirror_offset = row
    if cfg.data.mirror:
        for traj in train:
            flipped = np.ascontiguousarray(np.asarray(traj.frames)[:, :, ::-1])  # [T, H, W, 3] along W
            tables.append(cache.get_or_compute(model.obs_encoder, flipped))
            row += len(traj)
    log.info(f"frozen observation encoder: {row} frame features ready in {time.time() - started:.1f} s "
             f"({cache.hits} cached, {cache.misses} computed); training steps skip the encoder")
    return torch.cat(tables), offsets, mirror_offset


def adapt_frozen_batchnorm(cfg: DictConfig, model: ViNT, train: list) -> None:
    """``optim.recalibrate_frozen_bn``: the frozen observation encoder's BN statistics from the training frames."""
    from vint_adapt.model.freezing import is_frozen
    from vint_adapt.training.batchnorm import recalibrate_frozen_obs_encoder

    if not isinstance(model, ViNT) or not is_frozen(model.obs_encoder) or cfg.lora.enabled:
        raise ValueError("optim.recalibrate_frozen_bn=true needs a ViNT whose observation encoder is frozen "
                         "(task.freeze with backbone or obs_encoder, no LoRA)")
    per_batch = cfg.data.batch_size * (cfg.backbone.context_size + 1)  # frames one training batch encodes
    index = [(t, i) for t, traj in enumerate(train) for i in range(len(traj.frames))]
    order = torch.randperm(len(index), generator=torch.Generator().manual_seed(cfg.seed))
    chosen = [index[k] for k in order[: cfg.optim.bn_calibration_batches * per_batch].tolist()]
    frames = torch.from_numpy(np.stack([train[t].frames[i] for t, i in chosen])).permute(0, 3, 1, 2)
    used = recalibrate_frozen_obs_encoder(model, frames, per_batch)
    log.info("frozen observation encoder: BN statistics from %d training frames (%d batches; AdaBN)",
             len(frames), used)


def make_trainer(cfg: DictConfig, run_dir: Path, has_val: bool = True) -> tuple[pl.Trainer, ModelCheckpoint, Timer]:
    """A Lightning Trainer from ``cfg.trainer`` with CSV (+ offline wandb) logging, lr logging, a training timer
    that adds up across resumes, and best/last checkpoints, all written atomically (a failed write ends the fit).

    "best" is by validation loss, or by the training loss when the data has no test split, and holds the
    weights only (a third of a full checkpoint; ``model.pt`` is what later steps use). ``last.ckpt`` holds
    the whole training state and is rewritten at every validation (every epoch without one) by a callback
    of its own: Lightning's ``save_last`` (2.6) rewrites it only when "best" improves, so a resume could
    lose every step since.
    """
    from vint_adapt.runtime import configure_logging
    from vint_adapt.training.checkpoint_io import AtomicCheckpointIO

    configure_logging()  # here, not at start-up: collection and evaluation jobs never import Lightning
    checkpoint = ModelCheckpoint(
        dirpath=run_dir / "checkpoints", filename="best-{epoch}-{step}",
        monitor="val_total_loss" if has_val else "train/total_loss", mode="min", save_top_k=1,
        save_weights_only=True,
    )
    latest = ModelCheckpoint(dirpath=run_dir / "checkpoints", filename="last", monitor=None, save_top_k=1,
                             enable_version_counter=False)
    loggers: list[Any] = [CSVLogger(save_dir=str(run_dir), name="csv", version="")]
    if cfg.logger.wandb:
        from lightning.pytorch.loggers import WandbLogger

        loggers.append(WandbLogger(
            project=cfg.logger.project, save_dir=str(run_dir), offline=cfg.logger.wandb_mode == "offline",
            name=f"{cfg.task.name}-{run_dir.name}", config=OmegaConf.to_container(cfg, resolve=True),
        ))
    # null means "Lightning's default" for every key but check_val_every_n_epoch, where it is a setting
    trainer_kwargs = {k: v for k, v in OmegaConf.to_container(cfg.trainer, resolve=True).items()
                      if v is not None or k == "check_val_every_n_epoch"}
    timer = Timer()  # no limit; its elapsed time is saved in last.ckpt and restored by a resume
    callbacks = [checkpoint, latest, timer, LearningRateMonitor(logging_interval="step")]  # lr of each group
    trainer = pl.Trainer(default_root_dir=str(run_dir), logger=loggers, callbacks=callbacks,
                         plugins=[AtomicCheckpointIO()], **trainer_kwargs)
    return trainer, checkpoint, timer


KEPT_METRICS = "metrics_before_resume.csv"


def keep_metrics_for_resume(run_dir: Path) -> None:
    """Before a resumed fit: set ``csv/metrics.csv`` aside (Lightning's CSV logger deletes it on start).

    Rows kept from an earlier interrupted resume are merged in, so several kills in a row lose nothing.
    """
    current, kept = run_dir / "csv" / "metrics.csv", run_dir / "csv" / KEPT_METRICS
    if current.is_file():
        _write_metrics(kept, _merge_metrics(_read_metrics(kept), _read_metrics(current)))
        current.unlink()


def restore_kept_metrics(run_dir: Path) -> None:
    """After a resumed fit: ``csv/metrics.csv`` = the kept rows before the resume's first step + the new rows."""
    current, kept = run_dir / "csv" / "metrics.csv", run_dir / "csv" / KEPT_METRICS
    if kept.is_file():
        _write_metrics(current, _merge_metrics(_read_metrics(kept), _read_metrics(current)))
        kept.unlink()


def _read_metrics(path: Path) -> list[dict[str, str]]:
    """The rows of a metrics CSV. Rows with more fields than the header (two processes once appended to one
    file) are left out with a warning; the file itself is kept beside as ``<name>.malformed``, losing nothing."""
    import csv

    if not path.is_file():
        return []
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    good = [row for row in rows if None not in row]
    if len(good) < len(rows):
        kept = path.with_name(path.name + ".malformed")
        shutil.copy2(path, kept)
        log.warning("%s: %d of %d rows have more fields than its header (written by two processes?); they are "
                    "left out of the merged metrics, and the file is kept as %s", path, len(rows) - len(good),
                    len(rows), kept)
    return good


def _merge_metrics(old: list[dict[str, str]], new: list[dict[str, str]]) -> list[dict[str, str]]:
    """``old`` rows logged before the first step of ``new`` (a resume repeats the steps after its checkpoint), then ``new``."""
    if not new:
        return old
    first = min(int(float(row["step"])) for row in new)
    return [row for row in old if int(float(row["step"])) < first] + new


def _write_metrics(path: Path, rows: list[dict[str, str]]) -> None:
    import csv

    keys = sorted({key for row in rows for key in row})
    with atomic_write(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys)
        writer.writeheader()
        writer.writerows(rows)


def resume_path(cfg: DictConfig, run_dir: Path) -> str | None:
    """The checkpoint to resume from: ``task.resume`` (a file, or ``auto`` = this run's last.ckpt), checked to
    be a whole, safely loadable Lightning checkpoint (else the error names it and a good one beside it)."""
    from vint_adapt.training.checkpoint_io import check_resumable

    if not cfg.task.resume:
        return None
    remove_temporaries(run_dir / "checkpoints")  # a checkpoint write the kill cut short
    if cfg.task.resume == "auto":
        last = run_dir / LAST_CHECKPOINT
        return str(check_resumable(last)) if last.is_file() else None
    if not Path(cfg.task.resume).is_file():
        raise FileNotFoundError(f"task.resume: no checkpoint at {cfg.task.resume}")
    return str(check_resumable(cfg.task.resume))


def run_training(cfg: DictConfig, run_dir: Path) -> dict[str, Any]:
    """Train as the recipe says; write checkpoints, CSV metrics and ``model.pt``; return a summary."""
    from vint_adapt.runtime import keep_freed_memory

    keep_freed_memory()  # big activations reuse their pages instead of page-faulting every step
    run_dir = Path(run_dir)
    if rank_zero_only.rank == 0:  # DDP's other ranks start this same job in the folder rank 0 claimed
        claim_run_dir(run_dir, resume=cfg.task.resume, overwrite=cfg.task.overwrite)
    resume = resume_path(cfg, run_dir)  # checked before any work: a damaged checkpoint fails in seconds
    run_dir.mkdir(parents=True, exist_ok=True)
    write_text(run_dir / "resolved_config.yaml", OmegaConf.to_yaml(cfg, resolve=True))
    pl.seed_everything(cfg.seed, workers=True, verbose=False)
    task = goal_task(cfg)
    trainable, model, spec, base, fresh_adapter = build_run_model(cfg)
    check_lateral_shift(cfg, model)
    train, val, roots = load_run_data(cfg)
    sampling = SamplingConfig.from_config(cfg.data, cfg.backbone.context_size, cfg.backbone.len_traj_pred)
    if cfg.optim.recalibrate_frozen_bn and resume is None:  # a resumed run has its statistics in the checkpoint
        adapt_frozen_batchnorm(cfg, model, train)
    features, offsets, mirror_offset = frozen_obs_features(cfg, model, train, val)
    datamodule = ViNTDataModule(
        train, val, task, sampling, cfg.data.batch_size, cfg.data.num_workers, cfg.seed, frame_offsets=offsets,
        window_group=cfg.data.window_group, learn_angle=cfg.backbone.learn_angle,
        skip_perturbed=cfg.data.skip_perturbed, variation=TrainingVariation.from_config(cfg.data),
        mirror_offset=mirror_offset,
    )
    module = ViNTModule(
        trainable, OmegaConf.to_object(cfg.optim), learn_angle=cfg.backbone.learn_angle, seed=cfg.seed,
        frame_features=features, colour_jitter=cfg.data.colour_jitter,
        share_frames=cfg.data.window_group > 1 and features is None, fresh_goal_adapter=fresh_adapter,
    )
    n_trainable, n_total = count_parameters(model)
    log.info(f"{cfg.task.name}: {n_trainable:,} of {n_total:,} parameters trainable "
             f"({100 * n_trainable / max(1, n_total):.2f} %); {len(train)} train trajectories "
             f"({hours_of(train):.3f} h), {len(datamodule.train_set)} samples")
    if datamodule.train_set.cross_drive_matches is not None:
        log.info(f"data.cross_drive={cfg.data.cross_drive}: another drive of the town passed "
                 f"{datamodule.train_set.cross_drive_matches.coverage():.0%} of the training frames")
    if not val:
        log.warning("the datasets have no test split: validation is skipped, 'best' follows the training loss")
    if resume:
        keep_metrics_for_resume(run_dir)
    trainer, checkpoint, timer = make_trainer(cfg, run_dir, has_val=bool(val))
    for logger in trainer.loggers:
        logger.log_hyperparams({"trainable_params": n_trainable, "total_params": n_total,
                                "train_hours": hours_of(train)})
    try:
        trainer.fit(module, datamodule=datamodule, ckpt_path=resume)
        restore_kept_metrics(run_dir)
    finally:
        if cfg.logger.wandb:
            import wandb

            wandb.finish()
    train_seconds = timer.time_elapsed("train")  # every segment of a resumed run
    merged = model
    if cfg.lora.enabled:
        from vint_adapt.lora import merge_lora, save_lora

        save_lora(trainable, run_dir / "lora_adapter", base_checkpoint=base)
        merged = merge_lora(trainable)
    meta = dict(task=cfg.task.name, goal=cfg.task.goal, goal_options=getattr(task, "options", dict)(),
                waypoint_spacing=cfg.data.waypoint_spacing,
                metric_waypoint_spacing=float(train[0].metric_waypoint_spacing), fps=float(train[0].fps),
                camera=run_camera(cfg))
    model_path = save_model(run_dir / MODEL_FILE, merged, spec, **meta)
    if base and not cfg.lora.enabled:
        save_trained_parts(run_dir / TRAINED_PARTS_FILE, model, spec, base=base, **meta)
    summary = {
        "task": cfg.task.name, "goal": cfg.task.goal, "goal_options": meta["goal_options"], "adapter": spec["name"],
        "freeze": list(cfg.task.freeze),
        "lora": bool(cfg.lora.enabled), "train_hours": hours_of(train), "train_trajectories": len(train),
        "seed": cfg.seed, "trainable_params": n_trainable, "total_params": n_total,
        "train_seconds": train_seconds, "global_steps": trainer.global_step, "datasets": roots,
        "model_path": str(model_path), "best_checkpoint": checkpoint.best_model_path,
        # the weights this run started from: the backbone it adapted, or for a run from scratch none
        "backbone": str(base) if base else None,
        "metrics": {k: float(v) for k, v in trainer.callback_metrics.items() if v.numel() == 1},
    }
    write_json(run_dir / "train_summary.json", summary)
    return summary
