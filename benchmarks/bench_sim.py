"""Benchmark the driving domain: camera-env policy steps per second and collection wall time per hour.

Usage: ``python benchmarks/bench_sim.py [--town target] [--collect-hours 0.05] [--full-hour]``
Prints medians of several repeats, and the frame cost of each camera (``topdown`` against ``forward``) in the
same run. The hour figure is extrapolated from a shorter timed collection unless
``--full-hour`` is given (labelled either way).
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import dataclasses

import numpy as np

from vint_adapt.sim.autopilot import RouteAutopilot
from vint_adapt.sim.camera import make_camera
from vint_adapt.sim.collect import collect_dataset
from vint_adapt.sim.env import TownEnv
from vint_adapt.sim.route import Route
from vint_adapt.sim.towns import CAMERAS, get_town, load_town_config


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


def frame_milliseconds(town: str, camera: str, frames: int = 100, repeats: int = 5) -> tuple[float, float]:
    """(median ms per rendered frame along a route with one car ahead, s to build the camera) for ``camera``."""
    twn = get_town(dataclasses.replace(load_town_config(town), camera=camera))
    start = time.perf_counter()
    cam = make_camera(twn)
    build = time.perf_counter() - start
    route = Route(twn, twn.random_route(np.random.default_rng(0), 200.0))
    poses = [route.pose_at(s) for s in np.linspace(0.0, 150.0, frames)]
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for position, heading in poses:
            ahead = position + 10.0 * np.array([np.cos(heading), np.sin(heading)])
            cam.render(position, heading, [(ahead, heading, 4.5, 1.9, "vehicle")])
        times.append((time.perf_counter() - start) / frames * 1000.0)
    return float(np.median(times)), build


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
    for camera in CAMERAS:
        ms, build = frame_milliseconds(args.town, camera)
        print(f"  camera {camera:8s}: {ms:6.2f} ms per frame (median of 5 x 100), {build:.1f} s to rasterise the town")
    hours = 1.0 if args.full_hour else args.collect_hours
    seconds = collection_seconds(args.town, hours, args.workers)
    frames = int(round(hours * 3600 * 4))
    hour = seconds / hours
    kind = "measured" if args.full_hour else f"extrapolated from {frames} frames in {seconds:.1f} s"
    print(f"  collection ({args.workers} workers, with traffic): {frames / seconds:.0f} frames/s; "
          f"one hour (14400 frames) = {hour:.0f} s ({kind})")


if __name__ == "__main__":
    main()
