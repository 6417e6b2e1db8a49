"""SimCLR on source-town frames: a self-supervised EfficientNet for the ``backbone.encoder_init=simclr`` row.

The paper's adaptation table compares ViNT's navigation pretraining with generic visual representations, one
of them SimCLR (Chen et al., 2020): two random views of each frame, an encoder and a small projection MLP,
and the NT-Xent loss that makes each view pick its twin out of the batch. Here the frames are the same source
towns ``task=pretrain`` drives (``data.towns``), so the comparison holds the data fixed and changes only the
objective. ``task=simclr`` writes ``encoder.pt`` (the EfficientNet's state_dict in the project's weights-only
format), which ``backbone.encoder_init`` loads into a ViNT's encoders (:mod:`vint_adapt.model.encoder_init`).

The views (all batched, from torch's global generator, which Lightning seeds): a random resized crop (area
``crop_scale``..1, aspect 3/4..4/3), a horizontal flip with probability ``flip``, and the colour transforms of
:mod:`vint_adapt.data.augment` at ``colour_jitter``.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any

import lightning.pytorch as pl
import torch
import torch.nn.functional as F
from omegaconf import DictConfig, OmegaConf
from torch import nn
from torch.utils.data import DataLoader, Dataset

from vint_adapt.data.augment import apply_colour_transforms, random_colour_transforms
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.data.transforms import normalize_frames
from vint_adapt.model.efficientnet import build_efficientnet, feature_dim, pooled_conv_features
from vint_adapt.training.module import make_adamw, with_schedule

log = logging.getLogger(__name__)

ENCODER_FILE = "encoder.pt"


class FrameDataset(Dataset):
    """Every frame of some trajectories, as uint8 ``[3, H, W]``."""

    def __init__(self, trajectories: list[Trajectory]) -> None:
        self.trajectories = trajectories
        self.index = [(t, f) for t, traj in enumerate(trajectories) for f in range(len(traj))]

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, i: int) -> torch.Tensor:
        t, f = self.index[i]
        return torch.from_numpy(self.trajectories[t].frames[f].copy()).permute(2, 0, 1)


def random_views(frames: torch.Tensor, crop_scale: float, flip: float, colour_jitter: float) -> torch.Tensor:
    """One random view per uint8 frame ``[B, 3, H, W]``: colour transform, resized crop, flip; float 0..1."""
    if colour_jitter > 0:
        frames = apply_colour_transforms(frames, *random_colour_transforms(len(frames), colour_jitter))
    x = frames.float() / 255.0
    b = len(x)
    area = crop_scale + (1.0 - crop_scale) * torch.rand(b)
    aspect = torch.exp((torch.rand(b) - 0.5) * 2 * math.log(4 / 3))
    sx = torch.sqrt(area * aspect).clamp(max=1.0)  # the crop's width and height, as fractions of the frame
    sy = torch.sqrt(area / aspect).clamp(max=1.0)
    tx, ty = (1 - sx) * (2 * torch.rand(b) - 1), (1 - sy) * (2 * torch.rand(b) - 1)  # stays inside the frame
    mirror = torch.where(torch.rand(b) < flip, -1.0, 1.0)
    theta = torch.zeros(b, 2, 3)
    theta[:, 0, 0], theta[:, 0, 2], theta[:, 1, 1], theta[:, 1, 2] = sx * mirror, tx, sy, ty
    grid = F.affine_grid(theta.to(x.device), list(x.shape), align_corners=False)
    return F.grid_sample(x, grid, mode="bilinear", padding_mode="border", align_corners=False)


def nt_xent(z1: torch.Tensor, z2: torch.Tensor, temperature: float) -> tuple[torch.Tensor, torch.Tensor]:
    """(NT-Xent loss, share of views whose nearest other view is their twin) for projections ``[B, D]``."""
    z = F.normalize(torch.cat([z1, z2]), dim=1)
    logits = z @ z.T / temperature
    logits.fill_diagonal_(float("-inf"))  # a view is never its own positive
    n = len(z1)
    twins = torch.cat([torch.arange(n, 2 * n), torch.arange(n)]).to(z.device)
    return F.cross_entropy(logits, twins), (logits.argmax(dim=1) == twins).float().mean()


class SimCLRModule(pl.LightningModule):
    """An EfficientNet and a projection MLP trained with NT-Xent on pairs of random views."""

    def __init__(self, encoder: str, optim: Any, settings: Any) -> None:
        super().__init__()
        self.encoder = build_efficientnet(encoder, in_channels=3)
        width = feature_dim(self.encoder)
        self.projector = nn.Sequential(nn.Linear(width, 512), nn.ReLU(inplace=True),
                                       nn.Linear(512, int(settings.projection_dim)))
        self.optim, self.settings = optim, settings

    def _loss(self, frames: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        s = self.settings
        views = [random_views(frames, s.crop_scale, s.flip, s.colour_jitter) for _ in range(2)]
        z1, z2 = (self.projector(pooled_conv_features(self.encoder, normalize_frames(v))) for v in views)
        return nt_xent(z1, z2, s.temperature)

    def training_step(self, frames: torch.Tensor, batch_idx: int) -> torch.Tensor:  # noqa: D102 - Lightning hook
        loss, accuracy = self._loss(frames)
        if not torch.isfinite(loss):
            raise FloatingPointError(f"SimCLR loss is {loss.item()} at step {self.global_step}")
        self.log_dict({"train/total_loss": loss, "train/twin_accuracy": accuracy}, prog_bar=True)
        return loss

    def validation_step(self, frames: torch.Tensor, batch_idx: int) -> None:  # noqa: D102 - Lightning hook
        # the same views at every validation, whatever the training has drawn
        state = torch.random.get_rng_state()
        torch.manual_seed(batch_idx)
        loss, accuracy = self._loss(frames)
        torch.random.set_rng_state(state)
        self.log_dict({"val_total_loss": loss, "val/twin_accuracy": accuracy}, batch_size=len(frames))

    def configure_optimizers(self) -> Any:  # noqa: D102 - Lightning hook
        optimizer = make_adamw([{"params": list(self.parameters())}], lr=self.optim.lr,
                               weight_decay=self.optim.weight_decay)
        return with_schedule(optimizer, self.optim, self)


def run_simclr(cfg: DictConfig, run_dir: Path) -> dict[str, Any]:
    """``task=simclr``: train as ``cfg`` says on ``data.towns``' frames; write ``encoder.pt``; return a summary."""
    from vint_adapt.atomic import write_text
    from vint_adapt.checkpoint import save_checkpoint
    from vint_adapt.datasets import hours_of, load_run_data
    from vint_adapt.run_folder import claim_run_dir
    from vint_adapt.train import make_trainer, resume_path

    run_dir = Path(run_dir)
    claim_run_dir(run_dir, resume=cfg.task.resume, overwrite=cfg.task.overwrite)
    resume = resume_path(cfg, run_dir)
    write_text(run_dir / "resolved_config.yaml", OmegaConf.to_yaml(cfg, resolve=True))
    pl.seed_everything(cfg.seed, workers=True, verbose=False)
    train, val, roots = load_run_data(cfg)
    module = SimCLRModule(cfg.backbone.obs_encoder, OmegaConf.to_object(cfg.optim), cfg.simclr)
    loader = DataLoader(FrameDataset(train), batch_size=cfg.data.batch_size, shuffle=True, drop_last=True,
                        num_workers=cfg.data.num_workers)
    val_loader = DataLoader(FrameDataset(val), batch_size=cfg.data.batch_size, drop_last=True) if val else None
    log.info("simclr: %s on %d frames of %d trajectories (%.3f h), batch %d (x2 views)", cfg.backbone.obs_encoder,
             len(loader.dataset), len(train), hours_of(train), cfg.data.batch_size)
    trainer, checkpoint, timer = make_trainer(cfg, run_dir, has_val=val_loader is not None)
    trainer.fit(module, train_dataloaders=loader, val_dataloaders=val_loader, ckpt_path=resume)
    path = save_checkpoint(run_dir / ENCODER_FILE, module.encoder.state_dict(), kind="encoder",
                           encoder=cfg.backbone.obs_encoder, task=cfg.task.name)
    metrics = {k: float(v) for k, v in trainer.callback_metrics.items() if v.numel() == 1}
    return {"task": cfg.task.name, "encoder_path": str(path), "global_steps": trainer.global_step,
            "train_seconds": timer.time_elapsed("train"), "train_hours": hours_of(train),
            "datasets": roots, "metrics": metrics}
