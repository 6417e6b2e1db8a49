"""Benchmark helpers: machine probe, interleaved median timing (the machine is shared and noisy)."""

from __future__ import annotations

import json
import os
import platform
import statistics
import time
from pathlib import Path
from typing import Callable

import torch


def device_name(device: torch.device) -> str:
    if device.type == "cuda":
        return torch.cuda.get_device_name(device)
    name = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    name = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{name} ({os.cpu_count()} logical CPUs)"


def sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def matmul_gflops(device: torch.device, dtype: torch.dtype, n: int = 2048, repeats: int = 5) -> float | None:
    """Large square matmul throughput (median of ``repeats``), GFLOP/s; None if the dtype is unsupported."""
    try:
        a = torch.randn(n, n, device=device).to(dtype)
        b = torch.randn(n, n, device=device).to(dtype)
        a @ b
        sync(device)
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            a @ b
            sync(device)
            times.append(time.perf_counter() - t)
        return 2 * n**3 / statistics.median(times) / 1e9
    except (RuntimeError, TypeError):
        return None


def interleaved_medians(
    fns: dict[str, Callable[[], None]], repeats: int, warmup: int = 1, device: torch.device | None = None,
    settle: int = 0, prepare: dict[str, Callable[[], None]] | None = None,
) -> dict[str, dict[str, float]]:
    """Time each callable ``repeats`` times, round-robin (so load changes hit all variants alike).

    ``settle`` untimed calls precede each timed one: after another variant ran, the first call of a big
    training step re-faults the memory the other freed (glibc unmaps large blocks), which a training run,
    stepping one model, does not pay. ``prepare[name]``, where given, runs untimed before each call of
    ``name`` (e.g. an episode reset, when the figure is a per-step cost). Returns ``{name: {"median_s", "min_s", "max_s", "n"}}``.
    """
    device = device or torch.device("cpu")
    prepare = prepare or {}
    for name, fn in fns.items():
        for _ in range(warmup):
            prepare.get(name, lambda: None)()
            fn()
    sync(device)
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            for _ in range(settle):
                fn()
            prepare.get(name, lambda: None)()
            sync(device)
            t = time.perf_counter()
            fn()
            sync(device)
            times[name].append(time.perf_counter() - t)
    return {
        name: {"median_s": statistics.median(ts), "min_s": min(ts), "max_s": max(ts), "n": len(ts)}
        for name, ts in times.items()
    }


def load_average() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def write_json(path: str | os.PathLike, results: dict) -> Path:
    """Write ``results`` as indented JSON atomically (a temporary file renamed over ``path``)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(results, indent=2))
    os.replace(tmp, out)
    return out
