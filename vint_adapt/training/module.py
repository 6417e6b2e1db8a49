"""The Lightning module: ViNT + the official loss, AdamW and the paper's schedules, frozen parts kept frozen."""

from __future__ import annotations

import logging
import math
from typing import Any

import lightning.pytorch as pl
import torch
from torch import nn

from vint_adapt.config import OptimConfig
from vint_adapt.data.augment import check_strength, colour_augment_batch
from vint_adapt.data.transforms import distinct_frames, frame_keys, normalize_frames
from vint_adapt.model.freezing import frozen_submodules, set_train_mode
from vint_adapt.model.vint import GOAL_ADAPTER_MODULES
from vint_adapt.training.loss import compute_losses
from vint_adapt.training.metrics import DistanceHeadMetrics, make_loss_metrics

log = logging.getLogger(__name__)
# training batches that measure the model before a fresh fit's first step (goal-token scale, dormant units)
START_BATCHES = 8


def prepare_goal(goal: Any) -> Any:
    """Image goals travel as uint8 and are ImageNet-normalised here; other goal types pass through."""
    if isinstance(goal, torch.Tensor) and goal.dtype == torch.uint8:
        return normalize_frames(goal)
    return goal


def warmup_cosine(step: int, warmup_steps: int, total_steps: int, min_ratio: float = 0.0) -> float:
    """LR multiplier: linear warmup from 0 over ``warmup_steps``, then cosine decay to ``min_ratio``."""
    if warmup_steps > 0 and step < warmup_steps:
        return step / warmup_steps
    progress = min(1.0, (step - warmup_steps) / max(1, total_steps - warmup_steps))
    return min_ratio + (1.0 - min_ratio) * 0.5 * (1.0 + math.cos(math.pi * progress))


def is_adapter_parameter(name: str) -> bool:
    """Whether a parameter name (plain, LoRA- or wrapper-prefixed) belongs to the goal adapter."""
    return not set(GOAL_ADAPTER_MODULES).isdisjoint(name.split("."))


def parameter_groups(model: nn.Module, lr: float, adapter_lr: float | None) -> list[dict[str, Any]]:
    """The trainable parameters as AdamW groups: one at ``lr``, plus the goal adapter at ``adapter_lr``."""
    trainable = [(n, p) for n, p in model.named_parameters() if p.requires_grad]
    if adapter_lr is None or adapter_lr == lr:
        return [{"params": [p for _, p in trainable], "lr": lr}] if trainable else []
    adapter = [p for n, p in trainable if is_adapter_parameter(n)]
    rest = [p for n, p in trainable if not is_adapter_parameter(n)]
    return [g for g in ({"params": rest, "lr": lr}, {"params": adapter, "lr": adapter_lr}) if g["params"]]


def make_adamw(groups: list[dict[str, Any]], lr: float, weight_decay: float) -> torch.optim.AdamW:
    """AdamW with the fused kernel where every parameter allows it (CPU or CUDA floats).

    Same update within float rounding as the default per-parameter loop, which on CPU spends ~0.1-0.3 s a
    step on the 31M ViNT in ~500 small kernels (measured: 139 -> 65 ms at 1 thread).
    """
    params = [p for g in groups for p in g["params"]]
    fused = all(p.device.type in ("cpu", "cuda") and p.is_floating_point() for p in params)
    return torch.optim.AdamW(groups, lr=lr, weight_decay=weight_decay, fused=fused or None)


def with_schedule(optimizer: torch.optim.Optimizer, optim: Any, module: pl.LightningModule) -> Any:
    """``module.configure_optimizers``' answer for ``optimizer`` under ``optim.schedule``: the optimizer alone
    (constant), or with the per-step linear-warmup cosine decay over its trainer's whole run."""
    if optim.schedule == "constant":
        return optimizer
    trainer = module.trainer
    total = max(1, int(trainer.estimated_stepping_batches))
    # an epoch's optimizer steps from the loader itself: total / max_epochs is wrong whenever max_steps
    # stops the run first (800 steps "of" 1000 epochs made every warmup 0 steps)
    batches = trainer.num_training_batches
    steps_per_epoch = max(1, math.ceil(batches / trainer.accumulate_grad_batches)
                          if math.isfinite(batches) else math.ceil(total / max(1, trainer.max_epochs or 1)))
    warmup = int(round(optim.warmup_epochs * steps_per_epoch))
    warmup = min(warmup, total // 2)  # short runs still reach the peak LR
    scheduler = torch.optim.lr_scheduler.LambdaLR(
        optimizer, lambda step: warmup_cosine(step, warmup, total, optim.min_lr_ratio)
    )
    return {"optimizer": optimizer, "lr_scheduler": {"scheduler": scheduler, "interval": "step"}}


class NonFiniteLossError(FloatingPointError):
    """Training produced a NaN/inf loss; the run stops and the last good checkpoint is kept."""


class ViNTModule(pl.LightningModule):
    """Trains a :class:`~vint_adapt.ViNT` (or a LoRA-wrapped one) with the official ViNT objective."""

    def __init__(
        self,
        model: nn.Module,
        optim: OptimConfig | None = None,
        learn_angle: bool = True,
        alpha: float = 0.5,
        seed: int = 0,
        frame_features: torch.Tensor | None = None,
        colour_jitter: float = 0.0,
        share_frames: bool = False,
        fresh_goal_adapter: bool = False,
    ) -> None:
        """``optim``: the ``optim`` settings, whole (lr, schedule, adapter lr and phase, BN calibration);
        ``alpha``: the official loss weight of the distance term; ``frame_features``: the frozen encoder's
        per-frame features (training then reads them instead of encoding frames); ``fresh_goal_adapter``: the
        goal adapter is newly initialised on a pretrained backbone (``optim.match_goal_token`` then scales it)."""
        super().__init__()
        self.model = model
        # per-frame features of the frozen observation encoder (rows indexed by batch["obs_index"]); not
        # saved in checkpoints, recomputed (or read from the feature cache) when a run starts
        self.register_buffer("frame_features", frame_features, persistent=False)
        self.learn_angle = learn_angle
        self.optim = optim if optim is not None else OptimConfig()
        if colour_jitter and frame_features is not None:
            raise ValueError(
                f"data.colour_jitter={colour_jitter} needs the observation encoder to see each step's frames, but "
                "it is frozen and its features come from the feature cache; set data.feature_cache=false to "
                "augment through the frozen encoder, or data.colour_jitter=0"
            )
        self.colour_jitter = check_strength(colour_jitter)
        if int(self.optim.adapter_only_steps) < 0:
            raise ValueError(f"optim.adapter_only_steps must be >= 0, got {self.optim.adapter_only_steps}")
        self.adapter_only_steps = int(self.optim.adapter_only_steps)
        # batches of consecutive windows (data.window_group > 1): encode each distinct frame once per step
        self.share_frames = bool(share_frames)
        self._held: list[nn.Parameter] = []  # trainable non-adapter parameters held back while adapter-only
        self.alpha = alpha
        self.seed = seed
        self.bn_calibration_batches = int(self.optim.bn_calibration_batches)
        self._calibrated_at: int | None = None
        self._revived_at: int | None = None
        self._match_goal_token = bool(fresh_goal_adapter and self.optim.match_goal_token)
        self.train_metrics = make_loss_metrics("train/", learn_angle)
        self.val_metrics = make_loss_metrics("val/", learn_angle)
        self.val_distance = DistanceHeadMetrics("val/")

    # -- frozen parts (semantics: vint_adapt.model.freezing) -------------------------------------------
    def train(self, mode: bool = True) -> "ViNTModule":
        """Switch modes, but keep wholly frozen submodules (and their BN/dropout) in eval mode."""
        super().train(mode)
        set_train_mode(self.model, mode, getattr(self, "_frozen", None))
        return self

    def on_fit_start(self) -> None:
        """Find the frozen parts (and, with ``adapter_only_steps``, the parameters held back at first)."""
        if self.adapter_only_steps:
            named = [(n, p) for n, p in self.model.named_parameters() if p.requires_grad]
            self._held = [p for n, p in named if not is_adapter_parameter(n)]
            if len(self._held) == len(named):
                raise ValueError("optim.adapter_only_steps needs a trainable goal adapter (goal_encoder / "
                                 "compress_goal_enc), but none of its parameters train")
            if self.trainer.world_size > 1:  # DDP fixes the parameters it reduces when it wraps the model
                raise ValueError("optim.adapter_only_steps changes which parameters train during the fit, which "
                                 "DDP does not allow; run it on one device or use task.freeze=[backbone]")
        self._frozen = frozen_submodules(self.model)

    def _start_batches(self) -> list[dict[str, Any]]:
        """The fixed calibration batches, with the trained BNs' statistics refilled from them first (so the
        model is measured as validation would see it)."""
        batches = [self._to_device(b) for b in self.trainer.datamodule.calibration_batches(START_BATCHES)]
        self.recalibrate_batchnorm()
        return batches

    def match_goal_token_scale(self, batches: list[dict[str, Any]]) -> float:
        """Scale the fresh goal adapter's output to the observation tokens' norm on ``batches`` (the
        :meth:`_start_batches`; :mod:`.goal_token`), once."""
        from vint_adapt.model.goal_token import match_goal_token_scale

        gain, before, after = match_goal_token_scale(self.model, batches, self.predict_batch)
        self._match_goal_token = False
        log.info("goal tokens scaled x%.1f to the observation tokens' norm (optim.match_goal_token): mean norm "
                 "%.3g -> %.3g", gain, before, after)
        return gain

    def revive_dormant_units(self, tau: float, batches: list[dict[str, Any]]) -> list[int]:
        """Score the decoder MLP's units on ``batches`` (the :meth:`_start_batches`) and revive those at or
        below ``tau``; see :mod:`.dormant`."""
        from vint_adapt.model.dormant import dormancy_scores, revive_dormant_units

        scores = dormancy_scores(self.model, batches, self.predict_batch)
        generator = torch.Generator().manual_seed(self.seed * 1_000_003 + self.global_step)
        revived = revive_dormant_units(self.model, scores, tau, generator)
        self._revived_at = self.global_step
        widths = [len(s) for s in scores]
        log.info("step %d: revived dormant decoder units (optim.revive_dormant=%s): %s of %s per layer",
                 self.global_step, tau, revived, widths)
        return revived

    def _hold_back(self, held: bool) -> None:
        """Hold the non-adapter parameters (no gradient, eval mode, as if frozen) or release them."""
        if not self._held or self._held[0].requires_grad != held:
            return
        for param in self._held:
            param.requires_grad_(not held)
        self._frozen = frozen_submodules(self.model)
        set_train_mode(self.model, self.training, self._frozen)

    def on_train_batch_start(self, batch: Any, batch_idx: int) -> None:
        """Seed this step's randomness (dropout) from (seed, step) alone, so a resumed run repeats it, and
        re-assert eval mode of frozen parts (Lightning restores saved module modes after validation).

        Also the adapter-only phase: held back for steps ``< adapter_only_steps``, released after.
        """
        torch.manual_seed(self.seed * 1_000_003 + self.global_step)
        self._hold_back(self.global_step < self.adapter_only_steps)
        for module in self._frozen:
            module.eval()
        match = self._match_goal_token and self.global_step == 0  # a fresh fit only (a resume starts past 0)
        revive = self._revival_due()
        if match or revive:
            batches = self._start_batches()  # built once, for both measurements
            if match:
                self.match_goal_token_scale(batches)
            if revive:
                self.revive_dormant_units(float(self.optim.revive_dormant), batches)

    def _revival_due(self) -> bool:
        """``optim.revive_dormant``: before the first step (never again on a resume), and with
        ``optim.revive_dormant_every`` before every such multiple of steps."""
        every, step = int(self.optim.revive_dormant_every), self.global_step
        return (self.optim.revive_dormant is not None and self._revived_at != step
                and (step == 0 or (every > 0 and step % every == 0)))

    # -- steps ---------------------------------------------------------------------------------------
    def forward(self, obs: torch.Tensor, goal: Any) -> tuple[torch.Tensor, torch.Tensor]:
        """uint8 context frames and a raw goal -> (dist_pred, action_pred)."""
        return self.model(normalize_frames(obs), prepare_goal(goal))

    def predict_batch(self, batch: dict[str, Any]) -> tuple[torch.Tensor, torch.Tensor]:
        """(dist_pred, action_pred) for a training batch (through the frozen-feature table when there is one)."""
        if self.frame_features is not None and "obs_index" in batch:
            from vint_adapt.model.feature_cache import forward_from_features

            features = self.frame_features[batch["obs_index"]]
            current = normalize_frames(batch["obs"][:, -3:])
            return forward_from_features(self.model, features, prepare_goal(batch["goal"]), current)
        # shared frames in training with window groups, and always in eval mode (the same outputs, fewer encodes)
        if (self.share_frames or not self.training) and "obs_index" in batch and hasattr(self.model,
                                                                                        "forward_shared_frames"):
            frames, context_index = distinct_frames(batch["obs"], frame_keys(batch))
            return self.model.forward_shared_frames(normalize_frames(frames), context_index,
                                                    prepare_goal(batch["goal"]))
        return self(batch["obs"], batch["goal"])

    def _losses(self, batch: dict[str, Any], predictions: tuple[torch.Tensor, torch.Tensor] | None = None
                ) -> dict[str, torch.Tensor]:
        dist_pred, action_pred = predictions if predictions is not None else self.predict_batch(batch)
        return compute_losses(
            dist_pred.float(), batch["dist_label"], action_pred.float(), batch["actions"], batch["action_mask"],
            alpha=self.alpha, learn_angle=self.learn_angle,
        )

    def training_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        """One optimisation step on the official weighted loss (on colour-augmented frames when enabled)."""
        # with shared frames one transform per trajectory keeps a frame's look the same in every window using it
        groups = batch.get("traj_index") if self.share_frames else None
        losses = self._losses(colour_augment_batch(batch, self.colour_jitter, groups))
        if not torch.isfinite(losses["total_loss"]):
            last = self._last_saved_checkpoint()
            raise NonFiniteLossError(
                f"non-finite training loss ({losses['total_loss'].item()}) at global step {self.global_step}, "
                f"epoch {self.current_epoch}; stopping. Last good checkpoint: {last}. Lower optim.lr, set "
                "trainer.gradient_clip_val, or check the data."
            )
        batch_size = batch["obs"].shape[0]
        self.train_metrics.update(losses, batch_size)
        self.log("train/total_loss_step", losses["total_loss"], prog_bar=True, batch_size=batch_size)
        return losses["total_loss"]

    def _last_saved_checkpoint(self) -> str:
        """The most recently written checkpoint of this fit, or "none saved yet"."""
        import os

        paths = [path for callback in self.trainer.checkpoint_callbacks
                 for path in (callback.last_model_path, callback.best_model_path) if path and os.path.isfile(path)]
        return max(paths, key=os.path.getmtime) if paths else "none saved yet"

    def on_train_epoch_end(self) -> None:  # noqa: D102 - Lightning hook
        self.log_dict(self.train_metrics.compute(), sync_dist=True)
        self.train_metrics.reset()

    # -- BatchNorm statistics ----------------------------------------------------------------------------
    def recalibrate_batchnorm(self) -> int:
        """Recompute the trained BNs' statistics with the current weights (see :mod:`.batchnorm`); once per step."""
        from vint_adapt.training.batchnorm import recalibrate_batchnorm, trainable_batchnorms

        datamodule = getattr(self.trainer, "datamodule", None)
        norms = trainable_batchnorms(self.model)
        if (self.bn_calibration_batches <= 0 or not norms or self._calibrated_at == self.global_step
                or not hasattr(datamodule, "calibration_batches")):
            return 0
        batches = datamodule.calibration_batches(self.bn_calibration_batches)
        used = recalibrate_batchnorm(self.model, batches, lambda b: self.predict_batch(self._to_device(b)), norms)
        self._calibrated_at = self.global_step
        return used

    def _to_device(self, batch: dict[str, Any]) -> dict[str, Any]:
        return {key: value.to(self.device) for key, value in batch.items()}

    def on_validation_epoch_start(self) -> None:
        """Validate (and checkpoint) with BN statistics of the current weights."""
        from lightning.pytorch.trainer.states import TrainerFn

        if self.trainer.state.fn == TrainerFn.FITTING and not self.trainer.sanity_checking:
            self.recalibrate_batchnorm()

    def on_train_end(self) -> None:
        """The final weights get their BN statistics even when the last epoch had no validation."""
        self.recalibrate_batchnorm()

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> None:  # noqa: D102 - Lightning hook
        predictions = self.predict_batch(batch)
        self.val_metrics.update(self._losses(batch, predictions), batch["obs"].shape[0])
        self.val_distance.update(predictions[0], batch["dist_label"], batch["negative"])

    def on_validation_epoch_end(self) -> None:  # noqa: D102 - Lightning hook
        values = self.val_metrics.compute()
        self.log_dict(values, sync_dist=True)
        self.log_dict(self.val_distance.compute(), sync_dist=True)
        self.log("val_total_loss", values["val/total_loss"], prog_bar=True, sync_dist=True)
        self.val_metrics.reset()
        self.val_distance.reset()

    # -- optimisation --------------------------------------------------------------------------------
    def configure_optimizers(self) -> Any:
        """AdamW over the trainable parameters only (frozen ones get no optimizer state).

        With ``adapter_lr`` the goal adapter's parameters form a second group with that peak lr; the
        schedule scales both groups alike.
        """
        optim = self.optim
        groups = parameter_groups(self.model, optim.lr, optim.adapter_lr)
        if not groups:
            raise ValueError("nothing to train: every parameter is frozen (check task.freeze and lora)")
        optimizer = make_adamw(groups, lr=optim.lr, weight_decay=optim.weight_decay)
        return with_schedule(optimizer, optim, self)
