"""Speed of one pretraining step (full ViNT, image goals): today's step against shared-frame window groups.

Run (from the repository root; about two minutes on 2 CPU cores)::

    python benchmarks/bench_pretrain.py --out benchmarks/results/pretrain_cpu.json

Not a test: prints a table and writes JSON. Every figure is the median of interleaved repeats (see
``benchmarks/common.py``). One step = forward + backward + AdamW on a batch of 16 (``--batch``) windows of 6
context frames and an image goal, as ``task=pretrain`` trains:

* ``plain``: the official-equivalent eager model and per-parameter AdamW;
* ``optimized``: today's default training step (``backbone.fast``, fused AdamW), independent windows;
* ``window_group_k``: the same model, the batch made of runs of k consecutive windows of one trajectory
  (``data.window_group=k``), each distinct context frame encoded once (``ViNT.forward_shared_frames``);
* ``..._bf16``: the same under CPU bf16 autocast (``trainer.precision=bf16-mixed``).

The loss per sample is the same in every row; only how often a shared frame is encoded changes.
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.bench_model import H, W, make_step  # noqa: E402
from benchmarks.common import device_name, interleaved_medians, load_average, write_json  # noqa: E402
from vint_adapt import ViNT  # noqa: E402
from vint_adapt.data.transforms import distinct_frames, normalize_frames  # noqa: E402
from vint_adapt.model.fast import optimize_for_speed  # noqa: E402
from vint_adapt.runtime import keep_freed_memory  # noqa: E402

CONTEXT = 6  # frames per window (context_size 5 + the current frame)


def window_batch(batch: int, group: int, seed: int = 0) -> dict[str, torch.Tensor]:
    """A batch of ``batch`` windows in runs of ``group`` consecutive windows (1 = all independent)."""
    g = torch.Generator().manual_seed(seed)
    runs = -(-batch // group)
    pool = torch.randint(0, 256, (runs * (group + CONTEXT), 3, H, W), dtype=torch.uint8, generator=g)
    keys = torch.stack([run * (group + CONTEXT) + k + torch.arange(CONTEXT)
                        for run in range(runs) for k in range(group)])[:batch]
    return {"obs": pool[keys].reshape(batch, 3 * CONTEXT, H, W), "obs_index": keys,
            "goal": torch.randint(0, 256, (batch, 3, H, W), dtype=torch.uint8, generator=g)}


def forward_independent(model, b):
    return model(normalize_frames(b["obs"]), normalize_frames(b["goal"]))


def forward_shared(model, b):
    frames, index = distinct_frames(b["obs"], b["obs_index"])
    return model.forward_shared_frames(normalize_frames(frames), index, normalize_frames(b["goal"]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="benchmarks/results/pretrain_cpu.json")
    parser.add_argument("--batch", type=int, default=16)
    parser.add_argument("--groups", type=int, nargs="+", default=[4, 8])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    keep_freed_memory()
    device = torch.device("cpu")
    torch.manual_seed(0)
    base = ViNT()
    t0 = time.perf_counter()
    fns = {
        "plain": make_step(copy.deepcopy(base), lambda: window_batch(args.batch, 1), forward_independent, device,
                           optimized=False),
        "optimized": make_step(optimize_for_speed(copy.deepcopy(base)), lambda: window_batch(args.batch, 1),
                               forward_independent, device),
    }
    for k in args.groups:
        fns[f"window_group_{k}"] = make_step(optimize_for_speed(copy.deepcopy(base)),
                                             lambda k=k: window_batch(args.batch, k), forward_shared, device)
        fns[f"window_group_{k}_bf16"] = make_step(optimize_for_speed(copy.deepcopy(base)),
                                                  lambda k=k: window_batch(args.batch, k), forward_shared, device,
                                                  torch.bfloat16)
    load_start = load_average()
    rows = interleaved_medians(fns, args.repeats, device=device, settle=1)
    base_rate = args.batch / rows["optimized"]["median_s"]
    for name, row in rows.items():
        row["samples_per_s"] = args.batch / row["median_s"]
        row["x_vs_optimized"] = row["samples_per_s"] / base_rate
        row["x_vs_plain"] = rows["plain"]["median_s"] / row["median_s"]
    results = {
        "machine": {"device": device_name(device), "torch": torch.__version__, "threads": torch.get_num_threads(),
                    "load_average_start": load_start, "load_average_end": load_average()},
        "settings": {"batch": args.batch, "image": [H, W], "context_frames": CONTEXT, "repeats": args.repeats,
                     "statistic": "median of interleaved repeats, each after one untimed settling call"},
        "pretrain_step": rows,
        "wall_s": time.perf_counter() - t0,
    }
    print(f"\n== pretraining step, batch {args.batch} (median of {args.repeats}) ==")
    for name, row in rows.items():
        print(f"  {name:22s} {row['median_s'] * 1e3:8.1f} ms/step  {row['samples_per_s']:6.1f} samples/s  "
              f"x{row['x_vs_optimized']:4.2f} vs optimized  x{row['x_vs_plain']:4.2f} vs plain")
    out = write_json(args.out, results)
    print(f"wrote {out} ({results['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()
