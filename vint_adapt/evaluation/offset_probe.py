"""Offset probe: does a policy see that it sits off the lane centre, or turned from it, and steer back?

``python -m vint_adapt.evaluation.offset_probe MODEL[@LEAD_S] [...] --town test [--look-from TOWN] [--points 40]
[--out f.json] [--picture f.png]``

Closed-loop figures mix perception, control and compounding; this probe isolates the first link. On straight
route pieces of a town (no traffic), the car is placed in known states and its context frames are rendered
as if it had driven the last P+1 frames straight into them at cruise speed:

* ``offset`` sweep: ``d`` m left of the route lane's centre line (:data:`OFFSETS`), heading along the lane;
* ``heading`` sweep: on the centre line, turned ``a`` rad left of the lane (:data:`ANGLES`).

Each model then predicts its waypoints with its own task's goal, made exactly as in closed-loop evaluation
(``eval.goal_horizon_s`` = ``LEAD_S`` when given). Per sweep, model and waypoint the output gives the
least-squares ``slope`` of the waypoint's lateral coordinate (robot frame, metres) against the swept value,
the ``intercept`` (the lateral bias in the unperturbed state, m) and ``r2``. 0 is a policy blind to the
perturbation; ``autopilot`` holds the same fit for the data's driver from the same states, i.e. what the
action labels of such frames teach (-0.72 at the last waypoint for offsets: it steers back along a critically
damped path). Two goal variants:

* ``closed_loop``: the goal made at the perturbed pose (what the policy gets in closed loop: a position goal
  or a routing command then carries the perturbation too);
* ``vision_only``: the goal made as if the car were on the centre line heading along it, so only the frames
  carry the perturbation (an image goal is the same in both: it is rendered at the route pose ahead).

``--look-from generated:5`` draws the town's layout in another town's look
(:func:`~vint_adapt.sim.towns.with_look_of`), to tell what a blind policy owes to the look. Every model sees the
same points and frames (``--seed``, ``--points``): episode routes of the evaluation's seeds, one point every 10 m
of straight road, straight from 12 m behind to 12 m ahead (:func:`probe_points`).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import torch

from vint_adapt.atomic import write_json

OFFSETS = (-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5)  # metres, + = left of the lane centre
ANGLES = (-0.15, -0.1, -0.05, 0.0, 0.05, 0.1, 0.15)  # radians, + = turned left of the lane
SCHEMA = "vint_adapt.offset_probe/1"


def left_normal_sim(heading_sim: float) -> np.ndarray:
    """Unit vector to the LEFT of ``heading_sim`` in highway-env's y-down frame (:class:`~vint_adapt.sim.route.
    Route` measures offsets against the same convention). Computed here, not through :mod:`vint_adapt.geometry`:
    the top-down camera samples a raster, and a round trip through the world frame moves poses by ~1e-15 m, which
    flips samples on cell boundaries and changes the committed probe figures in their second decimal."""
    return np.array([np.sin(heading_sim), -np.cos(heading_sim)])


@dataclass
class ProbePoint:
    """A probe pose: a route (lane indices) and an arc length on it, lying on straight road."""

    lanes: list
    s: float


def probe_points(town: Any, count: int, seed: int = 1000, route_length: float = 150.0, spacing: float = 10.0,
                 behind: float = 12.0, ahead: float = 12.0, max_routes: int = 200) -> list[ProbePoint]:
    """Up to ``count`` straight-road points on the routes of episodes ``seed``, ``seed + 1``, ...: one every
    ``spacing`` m where the road is straight from ``behind`` m back (the context frames: 5 x 2 m at cruise
    speed) to ``ahead`` m on (the goal: 1.5 s x 8 m/s)."""
    from vint_adapt.evaluation.runner import episode_route
    from vint_adapt.sim.route import ROAD_PIECES, Route

    straight = ROAD_PIECES.index("straight")
    points: list[ProbePoint] = []
    for episode in range(max_routes):
        lanes = episode_route(town, seed + episode, route_length)
        route = Route(town, lanes)
        is_straight = route.piece == straight
        last = -np.inf
        for s in route.s:
            if s - last < spacing or s < behind or s > route.length - ahead:
                continue
            window = (route.s >= s - behind) & (route.s <= s + ahead)
            if is_straight[window].all():
                points.append(ProbePoint(list(lanes), float(s)))
                last = s
                if len(points) == count:
                    return points
    if not points:
        raise ValueError(f"town '{town.config.name}' has no straight road {behind + ahead:g} m long on its routes")
    return points


class OffsetScene:
    """Renders a probe point's context frames for a car off the centre line or angled to it (no traffic), and
    places the ego there."""

    def __init__(self, env: Any, context: int, step_m: float) -> None:
        self.env, self.context, self.step_m = env, int(context), float(step_m)

    def enter(self, point: ProbePoint) -> None:
        """Reset the env onto the point's route, the ego on the centre line at the point."""
        self.env.reset(seed=0, options={"route": point.lanes, "start_s": point.s})

    def pose(self, point: ProbePoint, offset: float, angle: float = 0.0, back: float = 0.0) -> tuple[np.ndarray, float]:
        """highway-env pose of a car that is now ``offset`` m left of the centre line at the point, heading
        ``angle`` rad left of the lane, ``back`` m earlier on its (straight) path."""
        position, lane_heading = self.env.route.pose_at(point.s)
        heading = float(lane_heading) - angle  # highway-env's y-down frame turns the other way
        now = np.asarray(position) + offset * left_normal_sim(lane_heading)
        return now - back * np.array([np.cos(heading), np.sin(heading)]), heading

    def frames(self, point: ProbePoint, offset: float, angle: float = 0.0) -> list[np.ndarray]:
        """The P+1 context frames, oldest first, of a car that drove straight at that pose up to the point."""
        ego = self.env.ego
        frames = []
        for k in range(self.context - 1, -1, -1):
            position, heading = self.pose(point, offset, angle, back=k * self.step_m)
            frames.append(self.env.camera.render(position, heading, [(position, heading, ego.LENGTH, ego.WIDTH, "ego")]))
        return frames

    def place(self, point: ProbePoint, offset: float, angle: float = 0.0) -> None:
        """Put the ego at the point, ``offset`` m left of the centre line, heading ``angle`` rad left of the lane."""
        self.env.place_ego(*self.pose(point, offset, angle))


def fit_lines(offsets: np.ndarray, lateral: np.ndarray) -> dict[str, list[float]]:
    """Per waypoint (columns of ``lateral`` [N, H]): least-squares slope and intercept against ``offsets`` [N],
    and the fit's r2."""
    design = np.stack([offsets, np.ones_like(offsets)], axis=1)
    coef, *_ = np.linalg.lstsq(design, lateral, rcond=None)
    residual = lateral - design @ coef
    total = ((lateral - lateral.mean(0)) ** 2).sum(0)
    r2 = 1.0 - (residual ** 2).sum(0) / np.maximum(total, 1e-12)
    return {"slope": coef[0].tolist(), "intercept": coef[1].tolist(), "r2": r2.tolist()}


def sweeps(offsets: Sequence[float], angles: Sequence[float]) -> dict[str, list[tuple[float, float, float]]]:
    """The probed states, ``(offset m, angle rad, the swept value)``: offsets heading along the lane, and angles
    on the centre line."""
    return {"offset": [(float(d), 0.0, float(d)) for d in offsets],
            "heading": [(0.0, float(a), float(a)) for a in angles]}


@torch.no_grad()
def probe_policy(policy: Any, scene: OffsetScene, points: Sequence[ProbePoint], offsets: Sequence[float],
                 angles: Sequence[float] = (), frames: dict | None = None) -> dict[str, Any]:
    """The probe's figures (module doc) for a :class:`~vint_adapt.evaluation.runner.ModelPolicy`, per sweep
    (``offset``; ``heading`` when ``angles`` are given) and goal variant. ``frames`` caches the rendered context
    frames by (point index, offset, angle) across models."""
    frames = {} if frames is None else frames
    figures: dict[str, Any] = {}
    for sweep, states in sweeps(offsets, angles).items():
        if not states:
            continue
        rows: dict[str, list] = {"closed_loop": [], "vision_only": []}
        swept = []
        for i, point in enumerate(points):
            scene.enter(point)
            centred_goal = policy.goals(scene.env)
            for offset, angle, value in states:
                key = (i, offset, angle)
                if key not in frames:
                    frames[key] = scene.frames(point, offset, angle)
                scene.place(point, offset, angle)
                for variant, goal in (("closed_loop", policy.goals(scene.env)), ("vision_only", centred_goal)):
                    policy.reset(scene.env)
                    for frame in frames[key]:
                        policy.observe(frame)
                    _, actions = policy.decide(goal)
                    rows[variant].append(actions[0, :, 1].double().numpy() * policy.normalizer)
                swept.append(value)
        figures[sweep] = {variant: {**fit_lines(np.asarray(swept), np.stack(lateral)), "samples": len(swept)}
                          for variant, lateral in rows.items()}
    return figures


def autopilot_reference(scene: OffsetScene, points: Sequence[ProbePoint], offsets: Sequence[float],
                        angles: Sequence[float] = (), horizon: int = 5) -> dict[str, Any]:
    """The same fits for the data's driver, :class:`~vint_adapt.sim.autopilot.RouteAutopilot`, driven from
    each state for ``horizon`` policy steps: the lateral coordinates of its poses in the start's robot frame
    are what the action labels of such a frame teach (perturbed samples are left out of training)."""
    from vint_adapt.geometry import to_robot_frame
    from vint_adapt.sim.autopilot import RouteAutopilot

    autopilot, figures = RouteAutopilot(), {}
    for sweep, states in sweeps(offsets, angles).items():
        if not states:
            continue
        rows, swept = [], []
        for point in points:
            for offset, angle, value in states:
                scene.enter(point)
                scene.place(point, offset, angle)
                origin, yaw = scene.env.ego_pose()
                lateral = []
                for _ in range(horizon):
                    scene.env.drive(autopilot)
                    lateral.append(to_robot_frame(scene.env.ego_pose()[0], origin, yaw)[1])
                rows.append(lateral)
                swept.append(value)
        figures[sweep] = {**fit_lines(np.asarray(swept), np.asarray(rows)), "samples": len(swept)}
    return figures


def parse_model(spec: str) -> tuple[str, float | None]:
    """``PATH`` or ``PATH@LEAD_S`` -> (path, lead or None)."""
    path, _, lead = spec.partition("@")
    return path, (float(lead) if lead else None)


def run_probe(models: Sequence[str], town: Any = "test", count: int = 40, seed: int = 1000,
              offsets: Sequence[float] = OFFSETS, angles: Sequence[float] = ANGLES) -> dict[str, Any]:
    """Probe each ``PATH[@LEAD_S]`` in ``models`` on the same points of ``town`` (a name or a
    :class:`~vint_adapt.sim.towns.TownConfig`; module doc)."""
    from vint_adapt.evaluation.runner import make_env, make_policy
    from vint_adapt.evaluation.settings import EvalConfig
    from vint_adapt.sim.towns import resolve_town_config

    results: dict[str, Any] = {"schema": SCHEMA, "town": getattr(town, "name", town), "offsets": list(offsets),
                               "angles": list(angles), "autopilot": None, "models": {}}
    scenes: dict[str, tuple[OffsetScene, list, dict]] = {}  # by camera: the same frames for every model
    for spec in models:
        path, lead = parse_model(spec)
        settings = EvalConfig(traffic=False, goal_horizon_s=lead, seed=seed)
        policy, meta = make_policy(path, resolve_town_config(town), settings)
        config = resolve_town_config(town, meta.get("camera"))
        if config.camera not in scenes:
            env = make_env(config, settings, policy.policy_hz)
            points = probe_points(env.town, count, seed, settings.route_length)
            scenes[config.camera] = (OffsetScene(env, policy.context, config.cruise_speed / policy.policy_hz),
                                     points, {})
        scene, points, frames = scenes[config.camera]
        if results["autopilot"] is None:
            results["autopilot"] = autopilot_reference(scene, points, offsets, angles,
                                                       horizon=int(policy.model.len_traj_pred))
        figures = probe_policy(policy, scene, points, offsets, angles, frames)
        results["models"][spec] = {"checkpoint": meta.get("checkpoint"), "task": meta.get("task"),
                                   "goal": policy.goal, "goal_lead_s": policy.goal_lead_s,
                                   "camera": config.camera, "points": len(points), **figures}
    return results


def offset_picture(results: dict[str, Any], path: str | Path, labels: Sequence[str] | None = None) -> Path:
    """Bar charts of each model's last-waypoint slope per sweep (closed loop and vision only), with the
    autopilot's: what the labels teach."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results["models"])
    labels = list(labels) if labels else [Path(n.split("@")[0]).name for n in names]
    shown = [sweep for sweep in ("offset", "heading") if sweep in results["models"][names[0]]]
    x = np.arange(len(names))
    fig, axes = plt.subplots(len(shown), 1, figsize=(max(6.0, 1.1 * len(names)), 3.2 * len(shown)), squeeze=False)
    units = {"offset": "last waypoint lateral (m) / car offset (m)", "heading": "last waypoint lateral (m) / car angle (rad)"}
    for ax, sweep in zip(axes[:, 0], shown):
        for shift, variant in ((-0.2, "closed_loop"), (0.2, "vision_only")):
            ax.bar(x + shift, [results["models"][n][sweep][variant]["slope"][-1] for n in names], 0.4, label=variant)
        ax.axhline(results["autopilot"][sweep]["slope"][-1], color="g", ls=":", label="autopilot (what labels teach)")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xticks(x, labels, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel(units[sweep], fontsize=8)
        ax.set_title(f"{sweep} sweep, town {results['town']} (the autopilot's slope: steers back; 0: blind)", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: print (and optionally write) each model's slopes."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("models", nargs="+", help="model files or run folders, PATH@LEAD_S for a goal lead (s)")
    parser.add_argument("--town", default="test")
    parser.add_argument("--look-from", help="draw the town in this other town's look (its layout kept): is a "
                        "failure the look's or the roads'?")
    parser.add_argument("--points", type=int, default=40)
    parser.add_argument("--seed", type=int, default=1000, help="first episode seed whose route gives points")
    parser.add_argument("--out", help="write the figures as JSON here")
    parser.add_argument("--picture", help="write the slope bar chart here (PNG)")
    parser.add_argument("--labels", nargs="*", help="short names for the picture, one per model")
    args = parser.parse_args(argv)
    if args.labels and len(args.labels) != len(args.models):
        parser.error(f"--labels gives {len(args.labels)} names for {len(args.models)} models")
    town: Any = args.town
    if args.look_from:
        from vint_adapt.sim.towns import resolve_town_config, with_look_of

        town = with_look_of(resolve_town_config(args.town), resolve_town_config(args.look_from))
    results = run_probe(args.models, town, args.points, args.seed)
    for sweep, reference in results["autopilot"].items():
        print(f"[{sweep}] autopilot (what the labels teach): slope {' '.join(f'{v:+.2f}' for v in reference['slope'])}")
        for name, figures in results["models"].items():
            cells = "  ".join(f"{v}: slope {' '.join(f'{x:+.2f}' for x in figures[sweep][v]['slope'])} "
                              f"bias {figures[sweep][v]['intercept'][-1]:+.2f} m" for v in ("closed_loop", "vision_only"))
            print(f"[{sweep}] {name}  ({figures['goal']}, {figures['points']} points)  {cells}")
    if args.out:
        write_json(args.out, results)
    if args.picture:
        offset_picture(results, args.picture, args.labels)
    return 0


if __name__ == "__main__":
    sys.exit(main())
