"""The official ViNT training loss and its logged similarities (``train_utils._compute_losses``)."""

from __future__ import annotations

import torch
import torch.nn.functional as F

LOSS_KEYS = ("dist_loss", "action_loss", "total_loss")
WAYPOINT_KEYS = ("action_waypts_cos_sim", "multi_action_waypts_cos_sim")
ORIENTATION_KEYS = ("action_orien_cos_sim", "multi_action_orien_cos_sim")


def loss_keys(learn_angle: bool = True) -> tuple[str, ...]:
    """Names of the values :func:`compute_losses` returns, official spelling."""
    return LOSS_KEYS + WAYPOINT_KEYS + (ORIENTATION_KEYS if learn_angle else ())


def masked_mean(per_sample: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Official action reduction: mean over non-batch dims, then ``mean(l * m) / (mean(m) + 1e-2)``."""
    while per_sample.dim() > 1:
        per_sample = per_sample.mean(dim=-1)
    if per_sample.shape != mask.shape:
        raise ValueError(f"per-sample values {tuple(per_sample.shape)} vs mask {tuple(mask.shape)}")
    mask = mask.to(per_sample.dtype)
    return (per_sample * mask).mean() / (mask.mean() + 1e-2)


def compute_losses(
    dist_pred: torch.Tensor,
    dist_label: torch.Tensor,
    action_pred: torch.Tensor,
    action_label: torch.Tensor,
    action_mask: torch.Tensor,
    alpha: float = 0.5,
    learn_angle: bool = True,
) -> dict[str, torch.Tensor]:
    """Official ViNT losses: ``total = alpha * 1e-2 * dist_loss + (1 - alpha) * action_loss``.

    ``dist_pred`` ``[B]`` or ``[B, 1]``; ``action_pred`` / ``action_label`` ``[B, H, 4]`` (``[B, H, 2]``
    without angles); ``action_mask`` ``[B]``. Returns scalars keyed by :func:`loss_keys`; cosine
    similarities are detached (logged only).
    """
    if action_pred.shape != action_label.shape:
        raise ValueError(f"action_pred {tuple(action_pred.shape)} vs label {tuple(action_label.shape)}")
    dist_loss = F.mse_loss(dist_pred.reshape(dist_label.shape).float(), dist_label.float())
    action_loss = masked_mean(F.mse_loss(action_pred, action_label, reduction="none"), action_mask)
    results = {"dist_loss": dist_loss, "action_loss": action_loss}

    with torch.no_grad():
        pred_xy, label_xy = action_pred[..., :2], action_label[..., :2]
        results["action_waypts_cos_sim"] = masked_mean(F.cosine_similarity(pred_xy, label_xy, dim=-1), action_mask)
        results["multi_action_waypts_cos_sim"] = masked_mean(
            F.cosine_similarity(pred_xy.flatten(1), label_xy.flatten(1), dim=-1), action_mask
        )
        if learn_angle:
            pred_cs, label_cs = action_pred[..., 2:], action_label[..., 2:]
            results["action_orien_cos_sim"] = masked_mean(
                F.cosine_similarity(pred_cs, label_cs, dim=-1), action_mask
            )
            results["multi_action_orien_cos_sim"] = masked_mean(
                F.cosine_similarity(pred_cs.flatten(1), label_cs.flatten(1), dim=-1), action_mask
            )

    results["total_loss"] = alpha * 1e-2 * dist_loss + (1 - alpha) * action_loss
    return results
