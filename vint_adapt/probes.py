"""Linear probes: where the information for a ViNT's action labels is, and where the model loses it.

``python -m vint_adapt.probes model.pt --data <dataset root> [--data <another root>] [--goal image]``

Ridge regressions onto the action labels (the samples with ``action_mask``, as in the loss), fitted on windows
of the datasets' ``train`` split and scored on windows of their ``test`` split, from:

* ``pixels``: the current frame average-pooled to 16x21 (a fixed, untrained view of the scene);
* ``pixels+motion+goal``: that, the current frame minus the previous and the oldest context frame, and the goal
  image (``pixels+motion`` for goals that are not images);
* ``encoder map`` / ``encoder pooled``: the observation encoder's last feature map of the current frame, before
  and after ViNT's global average pooling;
* ``decoder tokens`` / ``transformer out``: the decoder's input (context and goal tokens) and its Transformer's
  output, which the decoder MLP reads.

``model`` is the model's own prediction. Each row gives the held-out mean squared error (all waypoint
dimensions) and ``r2`` = 1 - mse / mse of the train-mean constant. On its own source towns 0-1 (session 12,
results/probes_session12.json) the shipped backbone's pooled encoder features scored r2 0.09 and its decoder
tokens -0.01, against 0.75 for 16x21 pixels of the current frame alone: the encoder is where the steering
information is lost.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from vint_adapt.atomic import write_json
from vint_adapt.data.transforms import normalize_frames

PIXEL_GRID = (16, 21)  # the pooled pixel view: ~4x4-pixel cells of a 64x85 frame
PENALTIES = (0.01, 0.1, 1.0, 10.0, 100.0)  # ridge penalties (per sample, on standardised inputs) tried


def ridge_predict(train_x: np.ndarray, train_y: np.ndarray, test_x: np.ndarray, penalty: float) -> np.ndarray:
    """Ridge regression on standardised inputs (``penalty`` x sample count on the squared weights), fitted on
    ``train`` and applied to ``test``; solved in the dual when there are more features than samples."""
    mean, scale = train_x.mean(0), train_x.std(0) + 1e-6
    a, b = (train_x - mean) / scale, (test_x - mean) / scale
    target = train_y - train_y.mean(0)
    n, d = a.shape
    if d > n:
        weights = a.T @ np.linalg.solve(a @ a.T + penalty * n * np.eye(n), target)
    else:
        weights = np.linalg.solve(a.T @ a + penalty * n * np.eye(d), a.T @ target)
    return b @ weights + train_y.mean(0)


def probe(train_x: np.ndarray, train_y: np.ndarray, test_x: np.ndarray, test_y: np.ndarray,
          penalties: Sequence[float] = PENALTIES) -> dict[str, float]:
    """Val MSE and r2 of the ridge probe whose penalty scores best on the last quarter of the train rows."""
    cut = len(train_x) * 3 // 4

    def held_out_error(penalty: float) -> float:
        predicted = ridge_predict(train_x[:cut], train_y[:cut], train_x[cut:], penalty)
        return float(((train_y[cut:] - predicted) ** 2).mean())

    penalty = min(penalties, key=held_out_error)
    mse = float(((test_y - ridge_predict(train_x, train_y, test_x, penalty)) ** 2).mean())
    constant = float(((test_y - train_y.mean(0)) ** 2).mean())
    return {"mse": mse, "r2": 1.0 - mse / constant, "penalty": float(penalty), "features": int(train_x.shape[1])}


def _pixels(frames: torch.Tensor) -> torch.Tensor:
    return F.adaptive_avg_pool2d(frames.float() / 255.0, PIXEL_GRID).flatten(1)


@torch.no_grad()
def probe_inputs(model: nn.Module, batch: dict[str, Any]) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
    """Every probe's inputs for one batch, and the model's own flattened action prediction."""
    from vint_adapt.model.hooks import run_hooked, unwrapped
    from vint_adapt.training.module import prepare_goal

    net = unwrapped(model)
    obs, goal = batch["obs"], batch["goal"]
    frames = obs.reshape(obs.shape[0], -1, 3, *obs.shape[-2:])
    current = frames[:, -1]
    inputs = {"pixels": _pixels(current)}
    motion = [inputs["pixels"], _pixels(current.float() - frames[:, -2].float()),
              _pixels(current.float() - frames[:, 0].float())]
    image_goal = torch.is_tensor(goal) and goal.dim() == 4
    if image_goal:
        motion.append(_pixels(goal))
    inputs["pixels+motion+goal" if image_goal else "pixels+motion"] = torch.cat(motion, 1)
    feature_map = net.obs_encoder.extract_features(normalize_frames(current))
    inputs["encoder map"] = feature_map.flatten(1)
    inputs["encoder pooled"] = feature_map.mean((2, 3))

    def grab(name: str, of_input: bool) -> Any:
        return lambda module, args, out: inputs.__setitem__(name, (args[0] if of_input else out).flatten(1))

    decoder = getattr(net, "decoder", None)
    hooks = []
    if decoder is not None and hasattr(decoder, "sa_decoder"):  # GNM has no Transformer decoder: no token probes
        hooks = [(decoder, grab("decoder tokens", True)), (decoder.sa_decoder, grab("transformer out", False))]
    predictions: list[torch.Tensor] = []
    run_hooked(model, [batch], lambda b: predictions.append(model(normalize_frames(b["obs"]),
                                                                  prepare_goal(b["goal"]))[1]), hooks)
    action = predictions[0]
    return inputs, action.flatten(1)


def _collect(model: nn.Module, batches: Sequence[dict[str, Any]]
             ) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray]:
    """(probe inputs, labels, the model's predictions) of the batches' samples that have an action label."""
    columns: dict[str, list[torch.Tensor]] = {}
    labels, predictions, masks = [], [], []
    for batch in batches:
        inputs, action = probe_inputs(model, batch)
        for name, value in inputs.items():
            columns.setdefault(name, []).append(value)
        labels.append(batch["actions"].flatten(1))
        predictions.append(action)
        masks.append(batch["action_mask"])
    keep = torch.cat(masks).numpy() > 0

    def labelled_rows(parts: list[torch.Tensor]) -> np.ndarray:
        return torch.cat(parts).double().numpy()[keep]

    return ({name: labelled_rows(parts) for name, parts in columns.items()}, labelled_rows(labels),
            labelled_rows(predictions))


def run_probes(model: nn.Module, train_batches: Sequence[dict[str, Any]], test_batches: Sequence[dict[str, Any]],
               penalties: Sequence[float] = PENALTIES) -> dict[str, dict[str, float]]:
    """Every probe (and the model's own prediction) on the labelled samples of ``test_batches``, fitted on
    those of ``train_batches``."""
    model = model.eval()
    train_x, train_y, _ = _collect(model, train_batches)
    test_x, test_y, predicted = _collect(model, test_batches)
    if len(train_y) < 8 or len(test_y) < 1:
        raise ValueError(f"too few samples with an action label to probe: {len(train_y)} train, {len(test_y)} test")
    constant = float(((test_y - train_y.mean(0)) ** 2).mean())
    own = float(((test_y - predicted) ** 2).mean())
    results = {"constant": {"mse": constant, "r2": 0.0, "samples_train": len(train_y), "samples_test": len(test_y)},
               "model": {"mse": own, "r2": 1.0 - own / constant}}
    for name in train_x:
        results[name] = probe(train_x[name], train_y, test_x[name], test_y, penalties)
    return results


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: print (and optionally write as JSON) the probes of one model on the given datasets."""
    from vint_adapt.diagnostics import split_batches
    from vint_adapt.training.build import load_model

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("model", help="a model.pt file")
    parser.add_argument("--data", action="append", required=True, help="an official-layout dataset root (repeatable)")
    parser.add_argument("--goal", default="image", help="task-spec name of the model's goal modality")
    parser.add_argument("--train-samples", type=int, default=4000, help="windows drawn from the train splits")
    parser.add_argument("--test-samples", type=int, default=1000, help="windows drawn from the test splits")
    parser.add_argument("--out", help="write the figures as JSON here")
    args = parser.parse_args(argv)
    model = load_model(args.model)
    shape = dict(goal=args.goal, context_size=model.context_size, len_traj_pred=model.len_traj_pred)
    train = split_batches(args.data, "train", samples=args.train_samples, **shape)
    test = split_batches(args.data, "test", samples=args.test_samples, **shape)
    results = run_probes(model, train, test)
    for name, row in results.items():
        print(f"{name:20s} mse {row['mse']:.4f}  r2 {row['r2']:+.3f}")
    if args.out:
        write_json(args.out, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
