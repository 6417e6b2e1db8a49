"""Model-level speed of the full-size ViNT on this machine: plain (official-equivalent) vs optimized paths.

Run (from the repository root; a few minutes on 2 CPU cores)::

    python benchmarks/bench_model.py --out benchmarks/results/cpu.json
    python benchmarks/bench_model.py --quick          # fewer repeats
    python benchmarks/bench_model.py --device cuda --batch 256   # on a GPU (benchmarks/gpu.sh runs the set)

Not a test: prints a table and writes JSON. Every figure is the median of several interleaved repeats
(baseline and optimized alternate, so load changes on a shared machine hit both alike); min/max are kept in
the JSON. Regimes (``--batch``, 16 by default, one training step = forward + backward + AdamW step; plain rows use the
official per-parameter AdamW, optimized rows the fused AdamW vint_adapt trains with):

* full fine-tune (image goal): plain eager vs ``optimize_for_speed`` (fp32; plus a bf16-autocast row);
* frozen encoder (ViNT-FE, both visual encoders frozen): plain vs optimized + per-frame feature cache for
  the observation encoder (the goal encoder still runs on ``cat(current, goal)``, forward only);
* GPS adapter on a frozen backbone (only the adapter trains; gradients flow through the frozen
  Transformer to its goal token): plain vs cached features;
* LoRA (``vint_adapt.lora``): plain vs optimized encoders;
* eval forward latency at batch 1 and 9; per-control-step latency of the rolling-cache policy
  (``vint_adapt.inference.ViNTPolicy``) vs the full batch-1 forward.
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from dataclasses import asdict
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.common import device_name, interleaved_medians, load_average, matmul_gflops, write_json  # noqa: E402
from vint_adapt import ViNT  # noqa: E402
from vint_adapt.inference import ViNTPolicy, inference_copy  # noqa: E402
from vint_adapt.lora import LoraSettings, apply_lora  # noqa: E402
from vint_adapt.model.fast import optimize_for_speed  # noqa: E402
from vint_adapt.model.feature_cache import forward_from_features  # noqa: E402
from vint_adapt.model.freezing import freeze_obs_encoder, set_train_mode  # noqa: E402
from vint_adapt.registry import get_adapter  # noqa: E402
from vint_adapt.runtime import keep_freed_memory  # noqa: E402
from vint_adapt.training.module import make_adamw  # noqa: E402

DEFAULT_BATCH = 16
H, W = 64, 85
FEATURE = 1280


def gps_encoder(token_dim: int = 512) -> torch.nn.Module:
    """The registered GPS goal adapter at ViNT's token size."""
    return get_adapter("gps")(token_dim=token_dim)


def loss_of(dist: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    return dist.float().square().mean() + actions.float().square().mean()


def make_step(model, batch_fn, forward, device, autocast_dtype=None, optimized=True):
    """One training step (forward, backward, AdamW). ``optimized=False``: the official loop's per-parameter
    AdamW; otherwise the fused AdamW that vint_adapt trains with."""
    params = [p for p in model.parameters() if p.requires_grad]
    if optimized:
        opt = make_adamw([{"params": params, "lr": 1e-4}], lr=1e-4, weight_decay=0.01)
    else:
        opt = torch.optim.AdamW(params, lr=1e-4, weight_decay=0.01)
    set_train_mode(model, True)  # frozen parts in eval mode, as in training
    batch = batch_fn()

    def step() -> None:
        if autocast_dtype is not None:
            with torch.autocast(device.type, dtype=autocast_dtype):
                out = forward(model, batch)
        else:
            out = forward(model, batch)
        loss = loss_of(*out)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    return step


def image_batch(device, batch, context=5):
    def fn():
        g = torch.Generator().manual_seed(0)
        return {
            "obs": torch.randn(batch, 3 * (context + 1), H, W, generator=g).to(device),
            "goal": torch.randn(batch, 3, H, W, generator=g).to(device),
            "feats": torch.randn(batch, context + 1, FEATURE, generator=g).abs().to(device),
            "gps": torch.randn(batch, 2, generator=g).to(device),
        }

    return fn


def fwd_images(model, b):
    return model(b["obs"], b["goal"])


def fwd_gps_images(model, b):
    return model(b["obs"], b["gps"])


def fwd_gps_cached(model, b):
    return forward_from_features(model, b["feats"], b["gps"])


def fwd_image_goal_cached(model, b):
    # the training path of ViNT-FE: obs features from the cache, the frozen image goal encoder on
    # cat(current, goal) (no parameter of it needs a gradient, so autograd records none of it)
    return forward_from_features(model, b["feats"], b["goal"], b["obs"][:, -3:])


def samples_per_s(result, batch):
    return batch / result["median_s"]


def bench_training(device, batch, repeats, results, log):
    torch.manual_seed(0)
    base_model = ViNT().to(device)
    rows = {}

    # --- full fine-tune
    plain = copy.deepcopy(base_model)
    fast = optimize_for_speed(copy.deepcopy(base_model))
    fast_bf16 = optimize_for_speed(copy.deepcopy(base_model))
    bf16_ok = device.type == "cuda" or torch.backends.mkldnn.is_available()
    fns = {
        "plain": make_step(plain, image_batch(device, batch), fwd_images, device, optimized=False),
        "optimized": make_step(fast, image_batch(device, batch), fwd_images, device),
    }
    if bf16_ok:
        fns["optimized_bf16_autocast"] = make_step(
            fast_bf16, image_batch(device, batch), fwd_images, device, torch.bfloat16)
    log("training: full fine-tune ...")
    r = interleaved_medians(fns, repeats, device=device, settle=1)
    rows["full_finetune"] = r
    del plain, fast, fast_bf16

    # --- frozen encoders (ViNT-FE)
    plain = copy.deepcopy(base_model)
    freeze_obs_encoder(plain)
    plain.goal_encoder.requires_grad_(False)
    fast = optimize_for_speed(copy.deepcopy(plain))
    log("training: frozen encoder ...")
    rows["frozen_encoder"] = interleaved_medians(
        {
            "plain": make_step(plain, image_batch(device, batch), fwd_images, device, optimized=False),
            "optimized_feature_cache": make_step(fast, image_batch(device, batch), fwd_image_goal_cached, device),
        },
        repeats, device=device, settle=1,
    )
    del plain, fast

    # --- GPS adapter on a frozen backbone
    gps_model = copy.deepcopy(base_model)
    gps_model.set_goal_encoder(gps_encoder(gps_model.obs_encoding_size))
    gps_model.to(device)
    gps_model.requires_grad_(False)
    freeze_obs_encoder(gps_model)
    gps_model.goal_encoder.requires_grad_(True)
    plain = gps_model
    cached = copy.deepcopy(gps_model)
    log("training: GPS adapter, frozen backbone ...")
    rows["gps_adapter_frozen_backbone"] = interleaved_medians(
        {
            "plain": make_step(plain, image_batch(device, batch), fwd_gps_images, device, optimized=False),
            "optimized_feature_cache": make_step(cached, image_batch(device, batch), fwd_gps_cached, device),
        },
        max(repeats, 5), device=device, settle=1,
    )
    # the cached step alone is milliseconds: time it over many steps for a stable figure
    step = make_step(cached, image_batch(device, batch), fwd_gps_cached, device)
    many = interleaved_medians({"x": lambda: [step() for _ in range(10)]}, 5, device=device)["x"]
    rows["gps_adapter_frozen_backbone"]["optimized_feature_cache"] = {
        k: (v / 10 if k.endswith("_s") else v) for k, v in many.items()
    }
    del plain, cached

    # --- LoRA (the MHA fast path is off under peft, as in training)
    torch.backends.mha.set_fastpath_enabled(False)
    try:
        lora_plain = apply_lora(copy.deepcopy(base_model), **asdict(LoraSettings()), verbose=False)
        lora_fast = apply_lora(optimize_for_speed(copy.deepcopy(base_model)), **asdict(LoraSettings()), verbose=False)
        log("training: LoRA ...")
        rows["lora"] = interleaved_medians(
            {
                "plain": make_step(lora_plain, image_batch(device, batch), fwd_images, device, optimized=False),
                "optimized": make_step(lora_fast, image_batch(device, batch), fwd_images, device),
            },
            repeats, device=device, settle=1,
        )
        del lora_plain, lora_fast
    finally:
        torch.backends.mha.set_fastpath_enabled(True)

    for row in rows.values():
        for variant in row.values():
            variant["samples_per_s"] = samples_per_s(variant, batch)
    results["training"] = rows


def bench_inference(device, repeats, results, log):
    torch.manual_seed(0)
    model = ViNT().to(device).eval()
    fast = optimize_for_speed(copy.deepcopy(model)).eval()
    folded = inference_copy(model)
    out = {}
    for batch in (1, 9):
        obs = torch.randn(batch, 18, H, W, device=device)
        goal = torch.randn(batch, 3, H, W, device=device)

        def run(m):
            def f():
                with torch.no_grad():
                    m(obs, goal)
            return f

        log(f"inference: forward batch {batch} ...")
        out[f"forward_batch{batch}"] = interleaved_medians(
            {"plain": run(model), "optimized": run(fast), "optimized_bn_folded": run(folded)},
            repeats * 3, device=device, settle=1,
        )

    # per control step: the full batch-1 forward (no cache) vs the rolling-cache policy
    frame = torch.randint(0, 256, (H, W, 3), dtype=torch.uint8)
    goal_img = torch.randint(0, 256, (H, W, 3), dtype=torch.uint8)
    obs1 = torch.randn(1, 18, H, W, device=device)
    goal1 = torch.randn(1, 3, H, W, device=device)
    policy_image = ViNTPolicy(model)  # traced (the default)
    policy_image_eager = ViNTPolicy(model, trace=False)
    policy_plain_cache = ViNTPolicy(model, optimize=False)
    gps_model = copy.deepcopy(model)
    gps_model.set_goal_encoder(gps_encoder())
    gps_model.eval()
    policy_gps = ViNTPolicy(gps_model)
    policy_gps_eager = ViNTPolicy(gps_model, trace=False)
    policy_gps_bf16 = ViNTPolicy(gps_model, decoder_dtype=torch.bfloat16)
    gps_goal = torch.tensor([[1.0, 0.5]], device=device)
    for p in (policy_image, policy_image_eager, policy_plain_cache):
        p.step(frame, goal_img)
    for p in (policy_gps, policy_gps_eager, policy_gps_bf16):
        p.step(frame, gps_goal)

    def full():
        with torch.no_grad():
            model(obs1, goal1)

    log("inference: control step ...")
    out["control_step_batch1"] = interleaved_medians(
        {
            "plain_full_forward": full,
            "rolling_cache_plain_model": lambda: policy_plain_cache.step(frame, goal_img),
            "rolling_cache_eager_optimized_image_goal": lambda: policy_image_eager.step(frame, goal_img),
            "rolling_cache_traced_image_goal": lambda: policy_image.step(frame, goal_img),
            "rolling_cache_eager_optimized_gps_goal": lambda: policy_gps_eager.step(frame, gps_goal),
            "rolling_cache_traced_gps_goal": lambda: policy_gps.step(frame, gps_goal),
            "rolling_cache_traced_gps_goal_bf16_decoder": lambda: policy_gps_bf16.step(frame, gps_goal),
            "image_goal_encoder_alone_eager_optimized": lambda: _goal_encoder_alone(policy_image_eager, device),
        },
        repeats * 4, device=device, settle=1,  # a robot loop runs one policy: its weights stay cached
    )
    results["inference"] = out


def _goal_encoder_alone(policy, device):
    x = torch.randn(1, 3, H, W, device=device)
    with torch.no_grad():
        policy.model.goal_encoder(x, x)


def print_table(results):
    def ms(v):
        return f"{v['median_s'] * 1e3:9.1f} ms"

    print("\n== machine ==")
    for k, v in results["machine"].items():
        print(f"  {k}: {v}")
    print(f"\n== training, batch {results['settings']['batch']} (samples/s, median) ==")
    for regime, row in results["training"].items():
        base = row["plain"]["samples_per_s"]
        for variant, v in row.items():
            print(f"  {regime:30s} {variant:26s} {v['samples_per_s']:8.1f} samples/s  ({ms(v)}/step)  x{v['samples_per_s'] / base:5.2f}")
    print("\n== inference latency (median) ==")
    for what, row in results["inference"].items():
        base = next(iter(row.values()))["median_s"]
        for variant, v in row.items():
            print(f"  {what:22s} {variant:36s} {ms(v)}  x{base / v['median_s']:5.2f} faster")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="benchmarks/results/cpu.json")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--batch", type=int, default=DEFAULT_BATCH, help="training batch (GPU throughput: 256)")
    parser.add_argument("--quick", action="store_true", help="3 repeats")
    parser.add_argument("--threads", type=int, default=None, help="torch.set_num_threads (default: torch's)")
    parser.add_argument("--malloc", choices=("keep", "default"), default="keep",
                        help="keep: glibc keeps freed memory, as training sets it (vint_adapt.runtime); default: as is")
    args = parser.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    malloc_kept = keep_freed_memory() if args.malloc == "keep" else False
    device = torch.device(args.device)
    repeats = 3 if args.quick else args.repeats
    t0 = time.perf_counter()

    def log(msg):
        print(f"[{time.perf_counter() - t0:6.1f}s] {msg}", flush=True)

    log("probing machine ...")
    results = {
        "machine": {
            "device": device_name(device),
            "torch": torch.__version__,
            "threads": torch.get_num_threads(),
            "interop_threads": torch.get_num_interop_threads(),
            "mkldnn": torch.backends.mkldnn.is_available(),
            "matmul_fp32_gflops": matmul_gflops(device, torch.float32),
            "matmul_bf16_gflops": matmul_gflops(device, torch.bfloat16),
            "load_average_start": load_average(),
        },
        "settings": {"batch": args.batch, "image": [H, W], "repeats": repeats, "malloc_keeps_freed_memory": malloc_kept,
                     "statistic": "median of interleaved repeats, each after one untimed settling call"},
        "reference_official_cpu": {"training_samples_per_s_batch16": 10.8, "forward_batch1_ms": 48.0},
    }
    bench_training(device, args.batch, repeats, results, log)
    bench_inference(device, repeats, results, log)
    results["machine"]["load_average_end"] = load_average()
    results["wall_s"] = time.perf_counter() - t0
    print_table(results)
    out = write_json(args.out, results)
    print(f"\nwrote {out} ({results['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()
