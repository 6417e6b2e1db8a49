"""Closed-loop evaluation in a town: a policy at 4 Hz, a waypoint controller at 20 Hz, metrics and pictures.

Entry points:

* :func:`evaluate_from_config` ``(cfg, checkpoint, out_dir) -> summary`` — what ``python -m vint_adapt
  task=evaluate`` and the training recipes (``task.evaluate_after``) call.
* :func:`evaluate` ``(town, policy, settings, out_dir) -> summary`` — the same from Python, with a
  :class:`Policy` object or ``"oracle"`` / ``"straight"`` / a model file path.

Each episode ``i`` uses seed ``eval.seed + i``: the route (drawn from ``numpy.random.default_rng(seed)``,
cut to the first lanes reaching ``eval.route_length``), the start (the route's start at cruise speed) and the
traffic (``env.reset(seed=seed)``) depend only on the seed, so two models see the same episodes.

Per policy step the policy gets the current frame (a model keeps the last P+1 frames; at the episode start
the queue is the first frame repeated) and a goal from :class:`~vint_adapt.evaluation.goals.GoalProvider`;
its waypoints are un-normalised with the model file's ``metric_waypoint_spacing * waypoint_spacing`` and
tracked by :class:`~vint_adapt.evaluation.controller.WaypointController` on every simulation step.

Town: with ``task=evaluate`` the town is ``env=`` (``cfg.env``); after training it is ``eval.env``
(default ``val``, the validation town; null = the training ``env``; ``test`` is evaluated on purpose).

Files written into ``out_dir``: ``summary.json`` (schema below), ``episodes.csv``
(:class:`~vint_adapt.evaluation.metrics.EpisodeResult` rows), ``lane_samples.npz`` (each episode's lateral
offset, in-lane flags, road piece and speed at every simulation step: :func:`read_lane_samples`), and with
``eval.pictures``: ``rollout.png`` (map, routes, driven paths, failures marked), ``frames.png`` +
``frames.gif`` (first episode's egocentric view with the predicted waypoints).

Summary keys (stable; :data:`SUMMARY_KEYS`):

=================== =====================================================================================
``schema``           ``"vint_adapt.eval/1"``
``policy``           ``checkpoint`` | ``oracle`` | ``straight`` | a custom policy's name
``checkpoint``       model file path, or null
``task``             the model file's training recipe name, or null
``goal``             task-spec name the goals were made with (``image`` / ``position`` / ``routing`` / ...),
                     ``route`` for oracle and straight
``town``             town config name; ``town_role`` its role; ``camera`` the camera it was seen through
                     (a model's own: the one recorded in its file)
``episodes``         number of episodes; ``seed`` the first seed; ``max_steps``; ``route_length`` (requested
                     minimum, m); ``mean_route_length`` (m, actual)
``success``          mean fraction of the route completed before a collision / leaving the road (1 if arrived)
``in_lane``          mean fraction of time the car body is inside the route lane
``collision_rate``   fraction of episodes ending in a collision
``offroad_rate``     fraction of episodes that left the road (|offset| > ``offroad_limit``)
``timeout_rate``     fraction of episodes that reached ``max_steps`` without arriving or failing
``arrival_rate``     fraction of episodes that reached the route end without a failure
``progress``         mean route progress fraction at the end of the episode
``lane_kept_rate``   fraction of episodes whose car centre never left the route lane (the paper's in-lane)
``reroutes``         mean re-plans of the route per episode after a turn off it (``eval.reroute``, else 0)
lane figures         :data:`~vint_adapt.evaluation.metrics.LANE_KEYS`: signed / absolute lateral offset and
                     in-lane per road piece, pooled over every simulation step (``metrics`` module doc);
                     ``straight_steady_offset``: the mean over episodes of |an episode's mean offset on
                     straights| (m), the offset a policy holds whichever side it is on
``steps``            total policy steps; ``steps_per_s`` policy steps per wall second (sim + policy +
                     controller); ``policy_ms`` median ms per policy call over every step (the control-step
                     speed, as a benchmark states it), ``policy_ms_mean`` their mean (with the first call's
                     one-off TorchScript tracing); ``wall_s`` episode loop seconds
``settings``         the evaluation settings used; ``files`` the written files (name -> path)
=================== =====================================================================================
"""

from __future__ import annotations

import logging
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from vint_adapt.atomic import atomic_write, write_json
from vint_adapt.evaluation.controller import WaypointController
from vint_adapt.evaluation.goals import GoalProvider
from vint_adapt.evaluation.settings import EvalConfig
from vint_adapt.evaluation.metrics import (LANE_KEYS, STEADY_AGGREGATES, EpisodeResult, EvalMetrics, LaneSamples,
                                           lane_statistics, write_episodes_csv)
from vint_adapt.geometry import sim_to_world, to_robot_frame
from vint_adapt.model.config import IMAGE_SIZE

log = logging.getLogger(__name__)

SCHEMA = "vint_adapt.eval/1"
SUMMARY_KEYS = (
    "schema", "policy", "checkpoint", "task", "goal", "town", "town_role", "camera", "episodes", "seed",
    "max_steps", "route_length", "mean_route_length", "success", "in_lane", "collision_rate", "offroad_rate",
    "timeout_rate", "arrival_rate", "progress", "centre_in_lane", "lane_kept_rate", "reroutes", *STEADY_AGGREGATES,
    *LANE_KEYS, "steps",
    "steps_per_s", "policy_ms", "policy_ms_mean", "wall_s", "settings", "files",
)
DATA_FPS = 4.0  # the collected datasets' frame rate: metric_waypoint_spacing = cruise_speed / DATA_FPS
SIM_HZ = 20
MODEL_FILE = "model.pt"
LANE_FILE = "lane_samples.npz"


# ------------------------------------------------------------------------------------------------ policies
class Policy:
    """A closed-loop policy: ``plan(env, obs)`` -> robot-frame waypoints ``[H, 2]`` in metres (x fwd, y left).

    Returning None drives straight. ``last_goal_frame`` may hold an image goal (pictures only). A policy with
    a ``steer`` controller (``steer(env) -> [acceleration, steering]``, the autopilot) drives the car itself
    at the simulation rate instead of handing waypoints to the waypoint controller.
    """

    name = "policy"
    goal: str | None = None
    policy_hz = 4
    waypoint_dt = 0.25  # [s] between consecutive waypoints: their spacing over it is the speed they ask for
    steer: Any = None
    goal_lead_s: float | None = None  # [s] how far ahead on the route the goal is given (goal-driven policies)
    goal_options: dict[str, Any] | None = None  # the goal task's resolved options (TaskSpec.options)

    def reset(self, env: Any) -> None:
        """Called after each ``env.reset``."""

    def plan(self, env: Any, obs: np.ndarray) -> np.ndarray | None:
        raise NotImplementedError

    def figures(self, results: list[EpisodeResult]) -> dict[str, Any]:
        """The policy's own measurements over the evaluated episodes (the summary's ``policy_figures``)."""
        return {}

    def pictures(self, town: Any, out_dir: Path) -> dict[str, str]:
        """The policy's own pictures of the evaluated episodes, written into ``out_dir``: {name: path}."""
        return {}


class OraclePolicy(Policy):
    """Waypoints from the route itself: ``horizon`` route points ``spacing`` metres apart ahead of the ego."""

    name, goal = "oracle", "route"

    def __init__(self, spacing: float, horizon: int = 5, waypoint_dt: float = 0.25) -> None:
        self.spacing, self.horizon, self.waypoint_dt = float(spacing), int(horizon), float(waypoint_dt)

    def plan(self, env: Any, obs: np.ndarray) -> np.ndarray:
        route = env.route
        s = float(env.progress) + self.spacing * np.arange(1, self.horizon + 1)
        points = np.array([route.pose_at(v)[0] for v in s])
        world = sim_to_world(points, 0.0)[0]
        position, yaw = env.ego_pose()
        return to_robot_frame(world, position, yaw)


class StraightPolicy(Policy):
    """No steering: waypoints straight ahead (the controller then steers exactly 0) at cruise speed."""

    name, goal = "straight", "route"

    def __init__(self, spacing: float, horizon: int = 5, waypoint_dt: float = 0.25) -> None:
        self.spacing, self.horizon, self.waypoint_dt = float(spacing), int(horizon), float(waypoint_dt)

    def plan(self, env: Any, obs: np.ndarray) -> np.ndarray:
        return np.stack([self.spacing * np.arange(1, self.horizon + 1), np.zeros(self.horizon)], axis=1)


class AutopilotPolicy(Policy):
    """The data collector's :class:`~vint_adapt.sim.autopilot.RouteAutopilot` (no perturbations): how well the
    driving a model imitates keeps its lane, measured like every other policy."""

    name, goal = "autopilot", "route"

    def __init__(self) -> None:
        from vint_adapt.sim.autopilot import RouteAutopilot

        self.steer = RouteAutopilot()

    def plan(self, env: Any, obs: np.ndarray) -> None:
        return None


class ModelPolicy(Policy):
    """A ViNT model with a task spec's goals.

    With ``cache=True`` (default) it steps :class:`vint_adapt.inference.ViNTPolicy` (each frame encoded once,
    BN folded; same outputs as the full forward up to rounding); otherwise it runs the plain
    ``model(obs_img, goal)`` under ``torch.no_grad`` on a queue of the last P+1 frames. Either way the
    context at the episode start is the first frame repeated.
    """

    name = "checkpoint"

    def __init__(self, model: torch.nn.Module, spec: Any, normalizer: float, cruise_speed: float,
                 goal_horizon_s: float | None = None, goal_name: str | None = None, cache: bool = True,
                 policy_hz: int = 4, goal_pace: str = "route", waypoint_spacing: int = 1) -> None:
        self.model = model.eval()
        self.spec = spec
        self.goal = goal_name or getattr(spec, "name", None)
        self.normalizer = float(normalizer)
        self.goals = GoalProvider(spec, normalizer, cruise_speed, goal_horizon_s, goal_pace)
        self.goal_lead_s = self.goals.horizon_s
        self.goal_options = dict(spec.options()) if hasattr(spec, "options") else None
        self.context = int(model.context_size) + 1
        self.policy_hz = int(policy_hz)
        self.waypoint_dt = int(waypoint_spacing) / self.policy_hz
        self.stepper = None
        if cache and hasattr(model, "encode_frames"):  # a ViNT (a GNM encodes its frames stacked, never alone)
            try:
                from vint_adapt.inference import ViNTPolicy

                self.stepper = ViNTPolicy(model)
            except Exception as exc:  # noqa: BLE001 - any failure: fall back to the plain forward
                import warnings

                warnings.warn(f"feature-cache stepper unavailable ({type(exc).__name__}: {exc}); "
                              "using the plain model forward", stacklevel=2)
        self._frames: deque = deque(maxlen=self.context)
        self._obs_img: torch.Tensor | None = None  # the plain forward's context (no stepper)
        self.last_dist: float | None = None
        self.last_goal_frame: np.ndarray | None = None

    def reset(self, env: Any) -> None:
        self._frames.clear()
        if self.stepper is not None:
            self.stepper.reset()

    @torch.no_grad()
    def predict(self, obs: np.ndarray, goal: Any) -> tuple[torch.Tensor, torch.Tensor]:
        """(dist [1, 1], normalised actions [1, H, 4 or 2]) for the new frame ``obs`` and a batched goal."""
        self.observe(obs)
        return self.decide(goal)

    @torch.no_grad()
    def observe(self, obs: np.ndarray) -> Any:
        """Take in the new frame; returns the context as the model sees it: the stepper's (observation tokens,
        current frame), else the normalised stacked frames ``[1, 3(P+1), H, W]`` (e.g. to score many goals)."""
        if self.stepper is not None:
            return self.stepper.observe(obs)
        from vint_adapt.data.transforms import frames_to_channels, normalize_frames

        if not self._frames:
            self._frames.extend([obs] * self.context)
        else:
            self._frames.append(obs)
        self._obs_img = normalize_frames(frames_to_channels(np.stack(self._frames))[None])
        return self._obs_img

    @torch.no_grad()
    def decide(self, goal: Any) -> tuple[torch.Tensor, torch.Tensor]:
        """(dist, normalised actions) for a batched goal from the context :meth:`observe` last took in."""
        if self.stepper is not None:
            return self.stepper.decide(goal)
        return self.model(self._obs_img, goal)

    def plan(self, env: Any, obs: np.ndarray) -> np.ndarray:
        goal = self.goals(env)
        dist, actions = self.predict(obs, goal)
        self.last_dist = float(dist.reshape(-1)[0])
        ctx = self.goals.last_context
        self.last_goal_frame = None if ctx is None else ctx.goal_frame
        return actions[0, :, :2].double().numpy() * self.normalizer


# ------------------------------------------------------------------------------------------------ episodes
def episode_route(town: Any, seed: int, route_length: float) -> list:
    """The route of an episode: a random route of ``seed``, cut to the first lanes reaching ``route_length``."""
    rng = np.random.default_rng(seed)
    lanes = town.random_route(rng, min_length=route_length)
    cut, total = [], 0.0
    for index in lanes:
        cut.append(index)
        total += town.lane(index).length
        if total >= route_length:
            break
    return cut


class _Recorder:
    """Wraps the controller; samples the lane state (:class:`LaneSamples`) before each control call."""

    def __init__(self, controller: Any) -> None:
        from vint_adapt.sim.env import half_extent_across

        self.controller = controller
        self._extent = half_extent_across
        self.lane = LaneSamples()

    def __call__(self, env: Any) -> np.ndarray:
        offset = float(env.lateral_offset)
        half_width = env.config.lane_width / 2
        across = self._extent(env.ego, float(env.route.heading[env.route_sample]))
        lane = self.lane
        lane.progress.append(float(env.progress))
        lane.offset.append(offset)
        lane.body_in.append(abs(offset) + across <= half_width)
        lane.centre_in.append(abs(offset) <= half_width)
        lane.piece.append(int(env.route.piece[env.route_sample]))
        lane.speed.append(float(env.ego.speed))
        # highway-env's frame has y down, so its positive curvature turns right; stored with the offset's sign
        lane.curvature.append(-float(env.route.curvature[env.route_sample]))
        return self.controller(env)

    @property
    def samples(self) -> int:
        """Simulation steps recorded."""
        return len(self.lane.offset)


@dataclass
class EpisodeTrace:
    """What the pictures need of an episode (world frame)."""

    route: np.ndarray  # [N, 2]
    path: np.ndarray  # [T, 2] driven positions, one per policy step
    failure: str
    failure_position: np.ndarray | None
    arrived: bool
    lane: dict = field(default_factory=dict)  # LaneSamples.arrays(): the per-simulation-step lane state
    frames: list = field(default_factory=list)  # first episode: (obs uint8 [H, W, 3], waypoints [H, 2] or None)
    policy_ms: list = field(default_factory=list)  # wall ms of each policy call


def run_episode(env: Any, policy: Policy, controller: WaypointController, settings: EvalConfig, index: int,
                record_frames: bool = False) -> tuple[EpisodeResult, EpisodeTrace]:
    """Drive one episode (seed ``settings.seed + index``) and measure it."""
    seed = settings.seed + index
    route = episode_route(env.town, seed, settings.route_length)
    start = time.perf_counter()
    obs, info = env.reset(seed=seed, options={"route": route})
    policy.reset(env)
    controller.reset()
    recorder = _Recorder(policy.steer or controller)
    path = [np.asarray(info["position"], dtype=np.float64)]
    frames: list = []
    failure, failure_progress, failure_position = "", None, None
    policy_ms: list[float] = []
    steps, arrived = 0, False
    for _ in range(settings.max_steps):
        t0 = time.perf_counter()
        waypoints = policy.plan(env, obs)
        policy_ms.append(1000.0 * (time.perf_counter() - t0))
        if record_frames:
            frames.append((obs, None if waypoints is None else np.asarray(waypoints)[:, :2].copy()))
        position, yaw = env.ego_pose()
        controller.set_waypoints(waypoints, position, yaw)
        obs, _, _, _, info = env.drive(recorder)
        steps += 1
        path.append(np.asarray(info["position"], dtype=np.float64))
        event = "collision" if info["collision"] else "off_road" if info["off_road"] else ""
        if event and not failure:
            failure, failure_progress = event, float(info["progress"])
            failure_position = path[-1].copy()
        if info["collision"] or (failure and settings.stop_on_failure):
            break
        if info["arrived"]:
            arrived = not failure
            break
    length = float(info["route_length"])
    progress_m = float(info["progress"])
    timeout = not failure and not arrived
    if failure:
        success = float(np.clip(failure_progress / length, 0.0, 1.0))
    else:
        success = 1.0 if arrived else float(np.clip(progress_m / length, 0.0, 1.0))
    n = max(recorder.samples, 1)
    lane = recorder.lane.arrays()
    result = EpisodeResult(
        episode=index, seed=seed, route_length=length, success=success, arrived=int(arrived),
        collision=int(failure == "collision"), off_road=int(failure == "off_road"), timeout=int(timeout),
        failure=failure or ("timeout" if timeout else ""), in_lane=float(lane["body_in"].sum() / n),
        centre_in_lane=float(lane["centre_in"].sum() / n),
        progress=float(np.clip(progress_m / length, 0.0, 1.0)), progress_m=progress_m,
        failure_progress_m=progress_m if failure_progress is None else failure_progress, steps=steps,
        sim_time=float(info["time"]),
        wall_s=time.perf_counter() - start, policy_ms=float(np.median(policy_ms)) if policy_ms else float("nan"),
        lane_kept=int(bool(lane["centre_in"].all())), reroutes=int(info.get("reroutes", 0)),
        lane=recorder.lane.statistics(),
    )
    trace = EpisodeTrace(route=env.route_polyline(), path=np.stack(path), failure=result.failure if failure else "",
                         failure_position=failure_position, arrived=arrived, frames=frames, lane=lane,
                         policy_ms=policy_ms)
    return result, trace


# ------------------------------------------------------------------------------------------------ evaluate
def make_env(town: Any, settings: EvalConfig, policy_hz: int = 4,
             image_size: tuple[int, int] = IMAGE_SIZE) -> Any:
    """The evaluation env: failures and time-outs are handled by the runner, not the env."""
    from vint_adapt.sim.env import TownEnv

    if SIM_HZ % policy_hz:
        raise ValueError(f"policy rate {policy_hz} Hz does not divide the {SIM_HZ} Hz simulation")
    return TownEnv(town, image_size=tuple(image_size), sim_hz=SIM_HZ, policy_hz=policy_hz,
                   traffic=settings.traffic, max_steps=None, min_route_length=settings.route_length,
                   auto_extend_route=False, terminate_off_road=False, reroute=settings.reroute)


def evaluate(town: Any, policy: Policy | str, settings: EvalConfig | None = None, out_dir: str | Path | None = None,
             meta: dict[str, Any] | None = None, waypoint_spacing: int = 1,
             image_size: tuple[int, int] = IMAGE_SIZE) -> dict[str, Any]:
    """Evaluate ``policy`` (a :class:`Policy`, ``"oracle"``, ``"straight"`` or a model file) in ``town``, with
    camera frames of ``image_size`` (height, width).

    ``town`` is anything :func:`vint_adapt.sim.towns.resolve_town_config` takes. Writes the files into
    ``out_dir`` when given; returns the summary (module docstring).
    """
    from vint_adapt.sim.towns import resolve_town_config

    settings = settings or EvalConfig()
    config = resolve_town_config(town)
    meta = dict(meta or {})
    if isinstance(policy, (str, Path)):
        policy, file_meta = make_policy(str(policy), config, settings, waypoint_spacing)
        meta = {**file_meta, **meta}
    # a model drives the town through the camera it was trained with
    config = resolve_town_config(config, meta.get("camera"))
    policy_hz = getattr(policy, "policy_hz", 4)
    env = make_env(config, settings, policy_hz, image_size)
    controller = WaypointController(config.cruise_speed, config.max_lateral_accel, settings,
                                    waypoint_dt=policy.waypoint_dt, policy_dt=1.0 / policy_hz)
    metrics = EvalMetrics()
    results: list[EpisodeResult] = []
    traces: list[EpisodeTrace] = []
    for i in range(settings.episodes):
        result, trace = run_episode(env, policy, controller, settings, i,
                                    record_frames=settings.pictures and out_dir is not None and i == 0)
        metrics.update(result)
        results.append(result)
        traces.append(trace)
    steps = int(sum(r.steps for r in results))
    wall = float(sum(r.wall_s for r in results))
    summary: dict[str, Any] = {
        "schema": SCHEMA, "policy": policy.name, "checkpoint": meta.get("checkpoint"), "task": meta.get("task"),
        "goal": policy.goal, "goal_lead_s": policy.goal_lead_s, "goal_options": policy.goal_options,
        "town": config.name, "town_role": config.role, "camera": config.camera,
        "episodes": len(results),
        "seed": settings.seed, "max_steps": settings.max_steps, "route_length": float(settings.route_length),
        "mean_route_length": float(np.mean([r.route_length for r in results])) if results else float("nan"),
        **metrics.compute(), **pooled_lane_statistics(traces),
        "policy_figures": policy.figures(results),
        "steps": steps, "steps_per_s": steps / wall if wall > 0 else float("nan"),
        **_policy_speed([ms for trace in traces for ms in trace.policy_ms]), "wall_s": wall,
        "settings": settings.to_dict(), "files": {},
    }
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = {"episodes_csv": str(write_episodes_csv(out / "episodes.csv", results)),
                 "lane_npz": str(write_lane_samples(out / LANE_FILE, traces))}
        if settings.pictures:
            from vint_adapt.evaluation.pictures import frame_strip, rollout_picture

            files["rollout_png"] = str(rollout_picture(env.town, traces, results, out / "rollout.png",
                                                       title=f"{policy.name} in {config.name}"))
            if traces and traces[0].frames:
                png, gif = frame_strip(traces[0].frames, env.camera.project, out / "frames.png", out / "frames.gif",
                                       max_frames=settings.strip_frames)
                files["frames_png"], files["frames_gif"] = str(png), str(gif)
            files.update(policy.pictures(env.town, out))
        files["summary_json"] = str(out / "summary.json")
        summary["files"] = files
        write_json(out / "summary.json", summary)
    return summary


def _policy_speed(step_ms: list[float]) -> dict[str, float]:
    """``policy_ms`` (median ms per policy call) and ``policy_ms_mean`` over every step of an evaluation."""
    if not step_ms:
        return {"policy_ms": float("nan"), "policy_ms_mean": float("nan")}
    return {"policy_ms": float(np.median(step_ms)), "policy_ms_mean": float(np.mean(step_ms))}


def pooled_lane_statistics(traces: list[EpisodeTrace]) -> dict[str, float]:
    """:func:`lane_statistics` over every simulation step of every episode (time-weighted, not per episode)."""
    if not traces:
        return dict.fromkeys(LANE_KEYS, float("nan"))
    pooled = {key: np.concatenate([t.lane[key] for t in traces])
              for key in ("offset", "body_in", "centre_in", "piece", "speed", "curvature")}
    return lane_statistics(**pooled)


def write_lane_samples(path: Path, traces: list[EpisodeTrace]) -> Path:
    """Save the per-simulation-step lane state of every episode: ``<field>_<episode>`` arrays in one ``.npz``."""
    arrays = {f"{key}_{i}": value for i, trace in enumerate(traces) for key, value in trace.lane.items()}
    with atomic_write(path) as handle:
        np.savez_compressed(handle, **arrays)
    return Path(path)


def read_lane_samples(path: str | Path) -> list[dict[str, np.ndarray]]:
    """The episodes of a ``lane_samples.npz`` (:func:`write_lane_samples`), in order, as dicts of arrays."""
    with np.load(path) as data:
        episodes: dict[int, dict[str, np.ndarray]] = {}
        for name in data.files:
            key, index = name.rsplit("_", 1)
            episodes.setdefault(int(index), {})[key] = data[name]
    return [episodes[i] for i in sorted(episodes)]


def resolve_checkpoint(path: str | Path) -> Path:
    """A run directory (its ``model.pt``) or a model file."""
    path = Path(path)
    if path.is_dir():
        path = path / MODEL_FILE
    if not path.is_file():
        raise FileNotFoundError(f"no model file at {path} (give a run directory with {MODEL_FILE} or a model file)")
    return path


def make_policy(kind_or_path: str, town: Any, settings: EvalConfig, waypoint_spacing: int = 1,
                cache: bool = True, policy_class: type[ModelPolicy] | None = None,
                **policy_options: Any) -> tuple[Policy, dict[str, Any]]:
    """``"oracle"`` / ``"straight"`` / ``"autopilot"`` / a model file or run directory -> (policy, summary meta).

    A model drives as a :class:`ModelPolicy`, or as ``policy_class`` (a subclass) built with ``policy_options``
    on top of the model file's own settings."""
    spacing = float(town.cruise_speed) / DATA_FPS * int(waypoint_spacing)  # cruise speed, at the data's rate
    dt = int(waypoint_spacing) / DATA_FPS
    if kind_or_path == "oracle":
        return OraclePolicy(spacing, settings.oracle_horizon, dt), {}
    if kind_or_path == "straight":
        return StraightPolicy(spacing, settings.oracle_horizon, dt), {}
    if kind_or_path == "autopilot":
        return AutopilotPolicy(), {}
    from vint_adapt.checkpoint import load_checkpoint
    from vint_adapt.registry import make_task
    from vint_adapt.training.build import load_model

    path = resolve_checkpoint(kind_or_path)
    payload = load_checkpoint(path)
    model = load_model(path)
    goal = payload.get("goal") or "image"
    spec = make_task(goal, payload.get("goal_options"))  # the task the model was trained with
    metric = payload.get("metric_waypoint_spacing")
    metric = float(metric) if metric is not None else float(town.cruise_speed) / DATA_FPS
    model_spacing = int(payload.get("waypoint_spacing") or waypoint_spacing)
    normalizer = metric * model_spacing
    fps = payload.get("fps") or DATA_FPS
    policy_hz = int(round(float(fps)))
    if policy_hz <= 0 or SIM_HZ % policy_hz or abs(float(fps) - policy_hz) > 1e-6:
        raise ValueError(f"{path}: model fps {fps} is not a divisor of the {SIM_HZ} Hz simulation")
    policy = (policy_class or ModelPolicy)(model, spec, normalizer, town.cruise_speed,
                                           goal_horizon_s=settings.goal_horizon_s, goal_name=goal, cache=cache,
                                           policy_hz=policy_hz, goal_pace=settings.goal_pace,
                                           waypoint_spacing=model_spacing, **policy_options)
    return policy, {"checkpoint": str(path), "task": payload.get("task"), "camera": payload.get("camera")}


def evaluation_town(cfg: Any) -> Any:
    """The town to evaluate in: ``cfg.env`` for ``task=evaluate``; else ``eval.env`` (null = ``cfg.env``); seen
    through ``data.camera`` when set (a model file's own camera still comes first: :func:`evaluate`)."""
    from omegaconf import OmegaConf

    from vint_adapt.sim.towns import resolve_town_config

    kind = OmegaConf.select(cfg, "task.kind", default="evaluate")
    name = OmegaConf.select(cfg, "eval.env", default=None)
    camera = OmegaConf.select(cfg, "data.camera", default=None)
    if kind != "evaluate" and name:
        return resolve_town_config(str(name), camera)
    env = cfg.env
    return resolve_town_config(OmegaConf.to_container(env, resolve=True) if OmegaConf.is_config(env) else env, camera)


def evaluate_from_config(cfg: Any, checkpoint: str | None, out_dir: Path) -> dict[str, Any]:
    """Hydra entry: evaluate ``checkpoint`` (or ``cfg.checkpoint``), or the ``cfg.policy`` sanity policy.

    Returns the summary (JSON-serialisable; also written with the other files into ``out_dir``).
    """
    from omegaconf import OmegaConf

    town = evaluation_town(cfg)
    settings = EvalConfig.from_node(OmegaConf.select(cfg, "eval"))
    image_size = tuple(OmegaConf.select(cfg, "data.image_size", default=IMAGE_SIZE))
    waypoint_spacing = int(OmegaConf.select(cfg, "data.waypoint_spacing", default=1) or 1)
    kind = OmegaConf.select(cfg, "policy", default="checkpoint")
    if kind == "navigate":
        from vint_adapt.navigation.navigate import navigation_policy

        policy, meta = navigation_policy(cfg, town, settings, waypoint_spacing)
    elif kind == "explore":
        from vint_adapt.navigation.explore import exploration_policy

        policy, meta = exploration_policy(cfg, town, settings, waypoint_spacing)
    else:
        if kind == "checkpoint":
            checkpoint = checkpoint or OmegaConf.select(cfg, "checkpoint")
            if not checkpoint:
                raise ValueError("policy=checkpoint needs checkpoint=<run dir or model.pt> (or policy=oracle|straight)")
        policy, meta = make_policy(str(checkpoint) if kind == "checkpoint" else str(kind), town, settings,
                                   waypoint_spacing)
    summary = evaluate(town, policy, settings, out_dir, meta=meta, image_size=image_size)
    log.info(f"evaluation ({summary['policy']}, goal={summary['goal']}, town={summary['town']}, "
             f"{summary['episodes']} episodes): success {summary['success']:.3f}, in-lane {summary['in_lane']:.3f}, "
             f"collisions {summary['collision_rate']:.2f}, off-road {summary['offroad_rate']:.2f}, "
             f"time-outs {summary['timeout_rate']:.2f}, arrived {summary['arrival_rate']:.2f}, "
             f"{summary['steps_per_s']:.1f} steps/s, policy step {summary['policy_ms']:.1f} ms (median)"
             f"{_figures_note(summary['policy_figures'])} -> {out_dir}")
    if "rollout_png" in summary.get("files", {}):
        log.info(f"rollout picture: {summary['files']['rollout_png']}")
    return summary


def _figures_note(figures: dict[str, Any]) -> str:
    """``", <the policy's own figures>"`` for the log line, or nothing when the policy has none."""
    return f", {figures}" if figures else ""
