"""Waypoint tracking for closed-loop evaluation: pure pursuit on predicted waypoints plus a cruise-speed loop.

A policy (ViNT, the oracle, the straight baseline) predicts waypoints in the robot frame (x forward, y left,
metres) at 4 Hz; :class:`WaypointController` stores them in the world frame at the pose they were predicted
from and, at every 20 Hz simulation step, re-expresses them in the current ego frame and steers with pure
pursuit towards the path point one look-ahead distance away.

highway-env's kinematic bicycle moves its *centre* along ``heading + beta`` with ``beta = atan(tan(delta)/2)``
and path curvature ``sin(beta) / (L/2)``. Pure pursuit is solved exactly for that model: the centre's arc
tangent to ``heading + beta`` through the target point (at bearing ``alpha``, distance ``d``) has curvature
``2 sin(alpha - beta) / d``; equating it with ``sin(beta) / l`` (``l = L/2``) gives
``beta = atan(2 l sin(alpha) / (d + 2 l cos(alpha)))`` in closed form (no loop through the last command).
On a circular path with the car on it this tracks with zero steady-state error.

Speed: with ``speed_from_waypoints`` the speed the waypoints themselves say — ViNT predicts the
positions of the next H frames, so their spacing over ``waypoint_dt`` seconds a step is the speed the data's
driver had there (slowing into turns, stopping behind traffic) — else (default) the town's cruise speed; capped
by the cruise speed and by ``sqrt(max_lateral_accel / |kappa|)`` for the curvature of the tracked waypoint
path, with a proportional loop.
Conventions (world frame, robot frame) come from :mod:`vint_adapt.geometry`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Optional

import numpy as np

from vint_adapt.geometry import from_robot_frame, to_robot_frame

EGO_HALF_LENGTH = 4.5 / 2  # EgoVehicle.LENGTH / 2 [m]


@dataclass
class ControllerConfig:
    """Gains of :class:`WaypointController` (the ``eval`` schema inherits them: ``eval.lookahead_min`` etc.)."""

    lookahead_min: float = 3.0  # [m]
    lookahead_time: float = 0.5  # [s]; look-ahead = max(lookahead_min, lookahead_time * speed)
    speed_gain: float = 1.5  # [1/s]
    max_lateral_accel: Optional[float] = None  # [m/s^2]; None = the town's max_lateral_accel
    min_speed: float = 2.0  # [m/s] floor of the curvature speed cap
    # target speed = the waypoints' own spacing / waypoint_dt (else cruise). Off: on the val town it changed
    # nothing (the curvature cap already slows a learned policy to the autopilot's junction speed, 4.3 m/s)
    speed_from_waypoints: bool = False
    # temporal ensembling: the path tracked is the weighted mean of the last n predictions' waypoints for the same
    # future instants (a prediction j policy steps old weighs decay**j; 1 = the newest prediction alone). Why: the
    # image policy's lane offset wanders from one prediction to the next (its views resolve the offset to a
    # pixel or two); averaging the overlapping predictions, each kept where it was made, steadies it
    waypoint_ensemble: int = 1
    waypoint_ensemble_decay: float = 0.5


def pursuit_steering(target: np.ndarray, half_length: float = EGO_HALF_LENGTH) -> float:
    """Steering angle (positive = left) whose steady arc takes the car centre through ``target``.

    ``target`` is a robot-frame point (x forward, y left). See the module docstring for the derivation.
    """
    x, y = float(target[0]), float(target[1])
    d = float(np.hypot(x, y))
    if d < 1e-6:
        return 0.0
    alpha = np.arctan2(y, x)
    beta = np.arctan2(2.0 * half_length * np.sin(alpha), d + 2.0 * half_length * np.cos(alpha))
    return float(np.arctan(2.0 * np.tan(beta)))


def lookahead_point(path: np.ndarray, distance: float) -> np.ndarray:
    """The point of a robot-frame polyline ``[N, 2]`` (ego at the origin) ``distance`` away from the ego.

    Takes the first crossing of the circle of radius ``distance`` after the path point closest to the ego;
    when the path ends inside the circle it is extended along its last segment.
    """
    path = np.asarray(path, dtype=np.float64)
    if len(path) == 1:
        path = np.vstack([np.zeros(2), path])
    r = np.hypot(path[:, 0], path[:, 1])
    start = int(np.argmin(r))
    if r[start] >= distance:  # far off the path: head for the path point after the closest one
        return path[min(start + 1, len(path) - 1)]
    for i in range(start, len(path) - 1):
        if r[i + 1] >= distance:
            a, b = path[i], path[i + 1]
            seg = b - a
            # |a + t seg| = distance, t in [0, 1]
            qa, qb, qc = seg @ seg, 2.0 * a @ seg, a @ a - distance * distance
            t = (-qb + np.sqrt(max(qb * qb - 4 * qa * qc, 0.0))) / (2 * qa) if qa > 1e-12 else 1.0
            return a + float(np.clip(t, 0.0, 1.0)) * seg
    a, b = path[-2], path[-1]
    seg = b - a
    norm = float(np.hypot(*seg))
    if norm < 1e-6:
        return b
    u = seg / norm
    # extend from the last point along the last segment until the circle
    qb, qc = 2.0 * b @ u, b @ b - distance * distance
    t = (-qb + np.sqrt(max(qb * qb - 4 * qc, 0.0))) / 2.0
    return b + max(t, 0.0) * u


def path_curvature(path: np.ndarray) -> float:
    """Largest |curvature| of a polyline ``[N, 2]`` from consecutive point triples (0 for < 3 points)."""
    path = np.asarray(path, dtype=np.float64)
    if len(path) < 3:
        return 0.0
    a, b, c = path[:-2], path[1:-1], path[2:]
    ab, bc, ca = np.linalg.norm(b - a, axis=1), np.linalg.norm(c - b, axis=1), np.linalg.norm(a - c, axis=1)
    cross = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    denom = ab * bc * ca
    ok = denom > 1e-3
    if not ok.any():
        return 0.0
    return float(np.max(2.0 * cross[ok] / denom[ok]))


def ensembled_path(predictions: list[np.ndarray], origin: np.ndarray, step: float, decay: float) -> np.ndarray:
    """The weighted mean path of overlapping world-frame predictions ``[H + 1, 2]`` (each from its own origin,
    newest first, one policy step apart) for the newest one's instants: point k of the result (k = 1..H, k
    waypoint intervals ahead) averages the points that prediction j steps old gives for that instant (its point
    ``k + j * step``, linearly interpolated, where it reaches that far), weighted ``decay**j``; point 0 is
    ``origin``. ``step``: waypoint intervals per policy step."""
    horizon = len(predictions[0]) - 1
    total, weight = np.zeros((horizon, 2)), np.zeros(horizon)
    ahead = np.arange(1, horizon + 1, dtype=np.float64)
    for age, path in enumerate(predictions):
        index = ahead + age * step
        reach = index <= horizon + 1e-9
        if not reach.any():
            break
        points = np.stack([np.interp(index[reach], np.arange(len(path)), path[:, d]) for d in range(2)], axis=1)
        total[reach] += decay**age * points
        weight[reach] += decay**age
    return np.vstack([origin, total / weight[:, None]])


class WaypointController:
    """``controller(env) -> [acceleration, steering]`` for :meth:`TownEnv.drive`, tracking the last waypoints.

    Call :meth:`set_waypoints` once per policy step with robot-frame metric waypoints and the pose they were
    predicted at; the controller is then queried at the simulation rate.
    """

    def __init__(self, cruise_speed: float, max_lateral_accel: float, config: ControllerConfig | None = None,
                 waypoint_dt: float = 0.25, policy_dt: float | None = None) -> None:
        self.config = config or ControllerConfig()
        if self.config.waypoint_ensemble < 1 or not 0.0 < self.config.waypoint_ensemble_decay <= 1.0:
            raise ValueError("eval.waypoint_ensemble must be >= 1 and eval.waypoint_ensemble_decay in (0, 1], got "
                             f"{self.config.waypoint_ensemble} and {self.config.waypoint_ensemble_decay}")
        self.cruise_speed = float(cruise_speed)
        self.waypoint_dt = float(waypoint_dt)  # [s] between consecutive waypoints (the policy's frame period)
        self.policy_dt = self.waypoint_dt if policy_dt is None else float(policy_dt)  # [s] between predictions
        self._history: deque[np.ndarray] = deque(maxlen=int(self.config.waypoint_ensemble))  # world, newest first
        self.max_lateral_accel = float(self.config.max_lateral_accel or max_lateral_accel)
        self._world: np.ndarray | None = None  # [N, 2] world-frame path (prediction origin first)
        self._speed_cap = self.cruise_speed
        self.last_target: np.ndarray | None = None  # robot-frame look-ahead point of the last call

    def reset(self) -> None:
        """Forget the waypoints (drive straight at cruise speed until new ones arrive)."""
        self._world, self._speed_cap, self.last_target = None, self.cruise_speed, None
        self._history.clear()

    def set_waypoints(self, waypoints: np.ndarray | None, origin: np.ndarray, yaw: float) -> None:
        """Robot-frame waypoints ``[H, 2]`` in metres predicted at world pose ``(origin, yaw)``; None = straight."""
        if waypoints is None or len(waypoints) == 0:
            self._world, self._speed_cap = None, self.cruise_speed
            self._history.clear()
            return
        local = np.vstack([np.zeros((1, 2)), np.asarray(waypoints, dtype=np.float64)[:, :2]])
        if not np.all(np.isfinite(local)):
            local = np.array([[0.0, 0.0], [1.0, 0.0]])
        self._world = from_robot_frame(local, origin, yaw)
        if self.config.waypoint_ensemble > 1:
            self._history.appendleft(self._world)
            self._world = ensembled_path(list(self._history), np.asarray(origin, dtype=np.float64)[:2],
                                         self.policy_dt / self.waypoint_dt, self.config.waypoint_ensemble_decay)
            local = to_robot_frame(self._world, origin, yaw)
        kappa = path_curvature(local)
        cap = np.sqrt(self.max_lateral_accel / kappa) if kappa > 1e-6 else np.inf
        cap = float(np.clip(cap, self.config.min_speed, self.cruise_speed))
        if self.config.speed_from_waypoints:
            told = float(np.linalg.norm(np.diff(local, axis=0), axis=1).mean()) / self.waypoint_dt
            cap = min(cap, told)
        self._speed_cap = cap

    def __call__(self, env) -> np.ndarray:  # noqa: ANN001 - TownEnv, imported lazily by callers
        position, yaw = env.ego_pose()
        speed = float(env.ego.speed)
        cfg = self.config
        acc = cfg.speed_gain * (self._speed_cap - speed)
        if self._world is None:
            self.last_target = None
            return np.array([acc, 0.0])
        local = to_robot_frame(self._world, position, yaw)
        distance = max(cfg.lookahead_min, cfg.lookahead_time * speed)
        target = lookahead_point(local, distance)
        self.last_target = target
        return np.array([acc, pursuit_steering(target)])
