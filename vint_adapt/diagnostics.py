"""Open-loop diagnostics of trained models on a dataset split: how well, and from what, they steer.

``python -m vint_adapt.diagnostics --data <dataset root> [--split test] [--goal position] model.pt [...]``

For each model, over the split's samples with an action label (``action_mask``):

* ``lateral_corr`` / ``lateral_slope``: correlation and least-squares slope of the predicted against the
  labelled lateral offset of the last waypoint (slope < 1: under-steering);
* ``vision_reliance``: the mean absolute change of that prediction when the observation frames of the batch
  are shuffled among its samples while each keeps its own goal, in the label's units (compare with
  ``label_mean_abs``). A model that steers from the goal alone scores near 0. For image goals the goal
  encoder's own current frame is shuffled with the observations.
* ``lateral_error_m`` / ``lateral_bias_m``: per predicted waypoint (1..H), the mean absolute and the mean
  signed (+ = left of the label) lateral error in metres against the label, in the robot frame; the same over
  the samples whose label turns (heading change at the last waypoint beyond 0.2 rad) as
  ``turning_lateral_error_m`` / ``turning_lateral_bias_m`` (``turning_share``: their share). Metres need the
  model file's ``metric_waypoint_spacing * waypoint_spacing`` (the CLI reads it).
* ``dist_mae`` / ``dist_spearman`` / ``dist_negative_auc``: the temporal-distance head on the same samples
  (:func:`distance_diagnostics`), with ``dist_mae_constant_guess`` for scale. Use ``--goal image`` for the
  distance to image goals that graph navigation relies on.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np
import torch
from torch import nn

from vint_adapt.atomic import write_json
TURNING_RAD = 0.2  # a label "turns" when its heading changes by more than this over the predicted horizon


@torch.no_grad()
def steering_diagnostics(model: nn.Module, batches: Iterable[dict[str, Any]], seed: int = 0,
                         metres_per_unit: float = 1.0) -> dict[str, Any]:
    """Lateral agreement, vision reliance and per-waypoint lateral error of ``model`` (eval mode) over
    ``batches`` (see the module doc); ``metres_per_unit`` un-normalises the waypoints."""
    from vint_adapt.data.transforms import normalize_frames
    from vint_adapt.training.module import prepare_goal

    model.eval()
    generator = torch.Generator().manual_seed(seed)
    predicted, labels, changes, errors, turning = [], [], [], [], []
    for batch in batches:
        mask = batch["action_mask"].bool()
        if not mask.any():
            continue
        obs, goal = normalize_frames(batch["obs"]), prepare_goal(batch["goal"])
        shuffled = obs[torch.randperm(obs.shape[0], generator=generator)]
        actions = model(obs, goal)[1]
        lateral = actions[:, -1, 1]
        label = batch["actions"]
        errors.append((actions[:, :, 1] - label[:, :, 1])[mask] * metres_per_unit)
        turning.append(torch.atan2(label[:, -1, 3], label[:, -1, 2]).abs()[mask] > TURNING_RAD)
        predicted.append(lateral[mask])
        labels.append(batch["actions"][:, -1, 1][mask])
        changes.append((lateral - model(shuffled, goal)[1][:, -1, 1])[mask].abs())
    if not labels:
        raise ValueError("no sample with an action label in these batches")
    pred, label = torch.cat(predicted).double().numpy(), torch.cat(labels).double().numpy()
    error, turns = torch.cat(errors).double().numpy(), torch.cat(turning).numpy()
    varied = label.size > 1 and label.std() > 1e-9 and pred.std() > 1e-12  # a straight drive has no slope
    return {
        "samples": int(label.size),
        "lateral_corr": float(np.corrcoef(label, pred)[0, 1]) if varied else float("nan"),
        "lateral_slope": float(np.polyfit(label, pred, 1)[0]) if varied else float("nan"),
        "vision_reliance": float(torch.cat(changes).mean()),
        "label_mean_abs": float(np.abs(label).mean()),
        "lateral_error_m": np.abs(error).mean(axis=0).round(4).tolist(),
        "lateral_bias_m": error.mean(axis=0).round(4).tolist(),
        "turning_share": float(turns.mean()),
        "turning_lateral_error_m": np.abs(error[turns]).mean(axis=0).round(4).tolist() if turns.any() else None,
        "turning_lateral_bias_m": error[turns].mean(axis=0).round(4).tolist() if turns.any() else None,
    }


@torch.no_grad()
def distance_diagnostics(model: nn.Module, batches: Iterable[dict[str, Any]]) -> dict[str, float]:
    """The distance head's MAE and rank correlation on positives and its negative-vs-positive AUC over
    ``batches`` (eval mode; :class:`~vint_adapt.training.metrics.DistanceHeadMetrics`), with the MAE of the
    best constant guess (the positives' median label) beside it."""
    from vint_adapt.data.transforms import normalize_frames
    from vint_adapt.training.metrics import DistanceHeadMetrics
    from vint_adapt.training.module import prepare_goal

    model.eval()
    metrics, labels = DistanceHeadMetrics(""), []
    for batch in batches:
        dist = model(normalize_frames(batch["obs"]), prepare_goal(batch["goal"]))[0]
        metrics.update(dist, batch["dist_label"], batch["negative"])
        labels.append(batch["dist_label"][~batch["negative"].bool()])
    label = torch.cat(labels).double()
    figures = {key: float(value) for key, value in metrics.compute().items()}
    figures["dist_mae_constant_guess"] = float((label - label.median()).abs().mean()) if label.numel() else float("nan")
    return figures


def split_batches(root: str | Sequence[str], split: str, goal: str, context_size: int, len_traj_pred: int,
                  batch_size: int = 32, seed: int = 0, samples: int | None = None) -> list[dict[str, Any]]:
    """The samples of one dataset split (of one root, or of several together) for the ``goal`` task spec, in
    fixed batches; with ``samples``, that many drawn at random (seeded) instead of all, in window order."""
    from torch.utils.data import DataLoader, Subset

    from vint_adapt.data import ViNTDataset
    from vint_adapt.data.format import load_dataset
    from vint_adapt.data.sampling import SamplingConfig
    from vint_adapt.registry import get_task

    roots = [root] if isinstance(root, (str, Path)) else list(root)
    trajectories = [t for r in roots for t in load_dataset(r, split)]
    if not trajectories:
        raise ValueError(f"{', '.join(map(str, roots))}: split '{split}' has no trajectories")
    sampling = SamplingConfig(context_size=context_size, len_traj_pred=len_traj_pred)
    dataset = ViNTDataset(trajectories, get_task(goal)(), sampling, seed=seed)
    if samples is not None and samples < len(dataset):
        chosen = torch.randperm(len(dataset), generator=torch.Generator().manual_seed(seed))[:samples]
        dataset = Subset(dataset, sorted(chosen.tolist()))
    return list(DataLoader(dataset, batch_size=batch_size, shuffle=False))


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: print (and optionally write as JSON) the diagnostics of each model."""
    from vint_adapt.checkpoint import load_checkpoint
    from vint_adapt.training.build import load_model

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("models", nargs="+", help="model.pt files (or run folders holding one)")
    parser.add_argument("--data", required=True, help="an official-layout dataset root")
    parser.add_argument("--split", default="test")
    parser.add_argument("--goal", default="position", help="task-spec name of the models' goal modality")
    parser.add_argument("--out", help="write the figures as JSON here")
    args = parser.parse_args(argv)
    results, batches = {}, None
    for name in args.models:
        path = Path(name) / "model.pt" if Path(name).is_dir() else Path(name)
        model = load_model(path)
        if batches is None:  # every model is compared on the same samples
            batches = split_batches(args.data, args.split, args.goal, model.context_size, model.len_traj_pred)
        payload = load_checkpoint(path)
        metres = float(payload.get("metric_waypoint_spacing") or 1.0) * int(payload.get("waypoint_spacing") or 1)
        figures = {**steering_diagnostics(model, batches, metres_per_unit=metres),
                   **distance_diagnostics(model, batches)}
        results[str(path)] = figures
        print(f"{str(path):60s} " + " ".join(f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}"
                                             for k, v in figures.items()))
    if args.out:
        write_json(args.out, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
