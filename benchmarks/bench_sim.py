"""Benchmark the driving domain: camera-env policy steps per second and collection wall time per hour.

Usage: ``python benchmarks/bench_sim.py [--town target] [--collect-hours 0.05] [--full-hour]``
Prints medians of several repeats. The hour figure is extrapolated from a shorter timed collection unless
``--full-hour`` is given (labelled either way).
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import numpy as np

from vint_adapt.sim.autopilot import RouteAutopilot
from vint_adapt.sim.collect import collect_dataset
from vint_adapt.sim.env import TownEnv


def steps_per_second(town: str, traffic: bool, per_sim_step: bool, steps: int = 200, repeats: int = 5) -> float:
    """Median policy steps/s; the autopilot acts every simulation step, or once per policy step via ``step``."""
    env = TownEnv(town, traffic=traffic, max_steps=None, auto_extend_route=True, terminate_off_road=False)
    env.reset(seed=0)
    autopilot = RouteAutopilot()
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            if per_sim_step:
                env.drive(autopilot)
            else:
                env.step(autopilot(env))
        rates.append(steps / (time.perf_counter() - start))
    return float(np.median(rates))


def collection_seconds(town: str, hours: float, workers: int) -> float:
    """Wall time of ``collect_dataset`` for ``hours`` of driving into a scratch folder."""
    scratch = tempfile.mkdtemp(prefix="bench_collect_")
    try:
        start = time.perf_counter()
        collect_dataset(town, os.path.join(scratch, "ds"), hours=hours, seed=0, progress=False, workers=workers)
        return time.perf_counter() - start
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def main() -> None:
    """Run the benchmark and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--town", default="target")
    parser.add_argument("--collect-hours", type=float, default=0.05)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--full-hour", action="store_true")
    args = parser.parse_args()
    print(f"town {args.town}, {os.cpu_count()} CPUs, frame 64x85, 20 Hz sim / 4 Hz policy")
    for traffic in (False, True):
        for per_sim in (False, True):
            label = "autopilot every sim step (drive)" if per_sim else "policy action per step (step)"
            rate = steps_per_second(args.town, traffic, per_sim)
            print(f"  {'with' if traffic else 'no  '} traffic, {label:34s}: {rate:7.1f} policy steps/s (median of 5)")
    hours = 1.0 if args.full_hour else args.collect_hours
    seconds = collection_seconds(args.town, hours, args.workers)
    frames = int(round(hours * 3600 * 4))
    hour = seconds / hours
    kind = "measured" if args.full_hour else f"extrapolated from {frames} frames in {seconds:.1f} s"
    print(f"  collection ({args.workers} workers, with traffic): {frames / seconds:.0f} frames/s; "
          f"one hour (14400 frames) = {hour:.0f} s ({kind})")


if __name__ == "__main__":
    main()
