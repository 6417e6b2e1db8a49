"""Benchmark closed-loop evaluation: policy steps per second (sim + goal + policy + 20 Hz controller; the
episode reset untimed), and each variant's policy call alone inside that loop (the figure an evaluation reports
as ``policy_ms``: the simulator runs between calls, so it is slower than the model-only step of
``bench_model.py``, whose weights stay in cache).

Usage: ``python benchmarks/bench_eval.py [--town test] [--steps 40] [--repeats 5] [--only NAME ...] [--out F]``

Variants, timed round-robin (the machine is shared and noisy), medians of ``--repeats``:

* ``oracle``: route waypoints, the simulation-only cost (camera frame, traffic, controller);
* ``vint_image_cached``: the full ViNT (default config, random weights), image goals rendered at the goal
  pose, stepped with the feature-cache policy (:class:`vint_adapt.inference.ViNTPolicy`);
* ``vint_image_plain``: the same model, plain ``model(obs_img, goal)`` on a frame queue (batch 1, no_grad);
* ``vint_position_cached``: the full ViNT with the GPS adapter and position goals (cached stepper);
  ``vint_position_cached_bf16`` the same with the Transformer and heads in bf16 (half the weight bytes read
  per call; outputs move by ~1e-3);
* ``navigate_r4`` / ``navigate_r8``: the image-goal ViNT navigating a map (:mod:`vint_adapt.navigation.navigate`,
  a chain of route images, ``graph.mode=route``): each step localises among the nodes within 4 / 8 hops (9 / 17
  candidates, one batched forward that also gives the waypoints towards the subgoal), plans and drives;
  ``reset`` records the chain. ``navigate_r4_every2`` / ``_every4`` localise every 2nd / 4th step only
  (``graph.localize_every``), a policy step in between. ``navigate_pixels_r4``: the node picked by the frame's
  pixels among the same 9 candidates (``graph.localize=pixels``), then one head forward for it alone.
  ``navigate_belief16``: the head's belief filter (``graph.tracking=belief``, 16 candidates scored per
  localisation), ``_every2`` / ``_every4`` localising every 2nd / 4th step, ``navigate_belief8`` / ``4``
  scoring 8 / 4 candidates (``graph.belief_candidates``). ``navigate_features_belief16``: the
  same filter scoring its candidates by the policy's own frame tokens (``graph.localize=features``: each node's
  token computed once per chain, at the untimed reset), then one policy step towards the subgoal.
* ``explore_bank16``: the image-goal ViNT exploring (:mod:`vint_adapt.navigation.explore`): every 8th step (or
  when the subgoal is reached) the 16 of a 150-frame bank that look most like the current frame are grounded in
  one batched forward and the best is chosen; a policy step towards it in between.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
import torch  # noqa: E402
from common import device_name, interleaved_medians, load_average  # noqa: E402

from vint_adapt.evaluation.controller import WaypointController  # noqa: E402
from vint_adapt.evaluation.runner import (  # noqa: E402
    DATA_FPS,
    EvalConfig,
    ModelPolicy,
    OraclePolicy,
    episode_route,
    make_env,
)
from vint_adapt.inference import ViNTPolicy  # noqa: E402
from vint_adapt.model.vint import ViNT  # noqa: E402
from vint_adapt.model.config import IMAGE_SIZE  # noqa: E402
from vint_adapt.navigation.explore import ExplorationPolicy, ImageBank  # noqa: E402
from vint_adapt.navigation.navigate import NavigationPolicy, empty_map  # noqa: E402
from vint_adapt.navigation.topomap import TopoMap  # noqa: E402
from vint_adapt.registry import get_task  # noqa: E402
from vint_adapt.sim.towns import load_town_config  # noqa: E402
from vint_adapt.training.build import build_goal_encoder  # noqa: E402


def make_runner(town: str, policy, steps: int, seed: int = 1000):
    """(reset, run, policy_ms): ``reset`` starts the same episode again (untimed: a per-episode cost, e.g. a
    route chain recorded); ``run`` drives ``steps`` policy steps of it; ``policy_ms`` collects the wall ms of
    every ``policy.plan`` call, timed as the evaluation times its ``policy_ms`` (the simulator runs between
    calls, so the model's weights are no longer in cache: a closed loop's step, not a model-only one)."""
    config = load_town_config(town)
    settings = EvalConfig(route_length=400.0, stop_on_failure=False, pictures=False)
    env = make_env(config, settings)
    controller = WaypointController(config.cruise_speed, config.max_lateral_accel, settings)
    route = episode_route(env.town, seed, settings.route_length)
    state = {}
    policy_ms: list[float] = []

    def reset() -> None:
        state["obs"], _ = env.reset(seed=seed, options={"route": route})
        policy.reset(env)
        controller.reset()

    def run() -> None:
        obs = state["obs"]
        for _ in range(steps):
            position, yaw = env.ego_pose()
            started = time.perf_counter()
            waypoints = policy.plan(env, obs)
            policy_ms.append(1000.0 * (time.perf_counter() - started))
            controller.set_waypoints(waypoints, position, yaw)
            obs, *_ = env.drive(controller)

    return reset, run, policy_ms


def _with_stepper(policy: ModelPolicy, stepper: ViNTPolicy) -> ModelPolicy:
    """``policy`` stepping ``stepper`` instead of its default one (a variant's inference setting)."""
    policy.stepper = stepper
    return policy


def _frame_bank(count: int) -> TopoMap:
    """A bank of ``count`` random camera-sized frames: the proposer's cost depends on their number, not content."""
    frames = np.random.default_rng(0).integers(0, 256, (count, *IMAGE_SIZE, 3), dtype=np.uint8)
    return TopoMap(frames, np.zeros(count, int), np.arange(count), np.zeros((count, 3)))


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--town", default="test")
    parser.add_argument("--steps", type=int, default=40, help="policy steps per timed repeat")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--only", nargs="+", default=None, help="time these variants alone (default: all)")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    torch.manual_seed(0)
    config = load_town_config(args.town)
    normalizer = config.cruise_speed / DATA_FPS
    image_model = ViNT().eval()  # the released configuration (context 5, 5 waypoints, 4 layers)
    gps_model = ViNT().eval()
    gps_model.set_goal_encoder(build_goal_encoder("gps", {}, gps_model))
    gps_model.eval()
    policies = {
        "oracle": OraclePolicy(normalizer, 5),
        "vint_image_cached": ModelPolicy(image_model, get_task("image")(), normalizer, config.cruise_speed),
        "vint_image_plain": ModelPolicy(image_model, get_task("image")(), normalizer, config.cruise_speed, cache=False),
        "vint_position_cached": ModelPolicy(gps_model, get_task("position")(), normalizer, config.cruise_speed),
        "vint_position_cached_bf16": _with_stepper(
            ModelPolicy(gps_model, get_task("position")(), normalizer, config.cruise_speed),
            ViNTPolicy(gps_model, decoder_dtype=torch.bfloat16)),
        **{f"navigate_r{radius}" + (f"_every{every}" if every > 1 else ""):
           NavigationPolicy(image_model, get_task("image")(), normalizer, config.cruise_speed, topomap=empty_map(),
                            mode="route", radius=radius, localize_every=every)
           for radius, every in ((4, 1), (8, 1), (4, 2), (4, 4))},
        "navigate_pixels_r4": NavigationPolicy(image_model, get_task("image")(), normalizer, config.cruise_speed,
                                               topomap=empty_map(), mode="route", radius=4, localize="pixels"),
        **{"navigate_belief16" + (f"_every{every}" if every > 1 else ""):
           NavigationPolicy(image_model, get_task("image")(), normalizer, config.cruise_speed, topomap=empty_map(),
                            mode="route", tracking="belief", localize_every=every)
           for every in (1, 2, 4)},
        **{f"navigate_belief{count}": NavigationPolicy(image_model, get_task("image")(), normalizer,
                                                       config.cruise_speed, topomap=empty_map(), mode="route",
                                                       tracking="belief", belief={"candidates": count})
           for count in (8, 4)},
        "navigate_features_belief16": NavigationPolicy(image_model, get_task("image")(), normalizer,
                                                       config.cruise_speed, topomap=empty_map(), mode="route",
                                                       tracking="belief", localize="features"),
        "explore_bank16": ExplorationPolicy(image_model, get_task("image")(), normalizer, config.cruise_speed,
                                            proposer=ImageBank(_frame_bank(150)), candidates=16, decide_every=8),
    }
    unknown = sorted(set(args.only or ()) - set(policies))
    if unknown:
        parser.error(f"--only: no variant named {unknown}; the variants are {sorted(policies)}")
    runners = {name: make_runner(args.town, policy, args.steps) for name, policy in policies.items()
               if not args.only or name in args.only}
    fns = {name: run for name, (_, run, _) in runners.items()}
    # settle=1: an untimed call of the same variant first, so its weights are warm in memory as in an evaluation
    timings = interleaved_medians(fns, repeats=args.repeats, warmup=1, settle=1,
                                  prepare={name: reset for name, (reset, _, _) in runners.items()})
    results = {
        "machine": {"device": device_name(torch.device("cpu")), "torch": torch.__version__,
                    "threads": torch.get_num_threads(), "load_average": load_average()},
        "town": args.town, "steps_per_repeat": args.steps, "repeats": args.repeats,
        "steps_per_s": {name: args.steps / t["median_s"] for name, t in timings.items()},
        "ms_per_step": {name: 1000 * t["median_s"] / args.steps for name, t in timings.items()},
        # median over every call, the first (TorchScript tracing) and the untimed settling runs included
        "policy_ms_in_loop": {name: statistics.median(ms) for name, (_, _, ms) in runners.items()},
        "timings": timings,
    }
    print(f"closed-loop evaluation, town {args.town}, {args.steps} policy steps x {args.repeats} repeats "
          f"(median), {results['machine']['device']}, load {results['machine']['load_average']}")
    for name in fns:
        print(f"  {name:26s} {results['steps_per_s'][name]:8.1f} steps/s  {results['ms_per_step'][name]:8.1f} ms/step"
              f"  policy call {results['policy_ms_in_loop'][name]:6.1f} ms (median)")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(results, indent=2))
    return results


if __name__ == "__main__":
    main()
