"""Rule-based route-following autopilot and the lane-recovery perturbation used to collect data.

:class:`RouteAutopilot` follows the route polyline (curvature feed-forward plus lateral / heading feedback)
with a curvature-aware speed profile and an
IDM-style gap keeper for anything in the route corridor ahead. :class:`LaneRecovery` *replaces* the steering
with a constant random angle for a short window (about 0.5 s) and then lets the autopilot correct: adding noise
on top of the controller would just be cancelled by it. Both are controllers for :meth:`TownEnv.drive`:
``controller(env) -> [acceleration, steering]`` with steering positive to the left (world convention).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vint_adapt.geometry import wrap_angle
from vint_adapt.sim.env import TownEnv, half_extent_across
from vint_adapt.sim.route import SPACING


def curve_speed(curvature: np.ndarray, cruise_speed: float, max_lateral_accel: float) -> np.ndarray:
    """The autopilot's speed limit where the route has ``curvature``: ``min(sqrt(a_lat / |kappa|), cruise)``."""
    kappa = np.abs(np.asarray(curvature, dtype=np.float64))
    return np.minimum(np.sqrt(max_lateral_accel / np.maximum(kappa, 1e-6)), cruise_speed)


@dataclass
class RouteAutopilot:
    """Path following + speed planning along ``env.route`` (called once per simulation step)."""

    settle_distance: float = 4.0  # [m] distance scale over which lateral errors are corrected
    preview: float = 0.5  # [m] curvature feed-forward look-ahead
    speed_gain: float = 1.5  # [1/s]
    comfort_decel: float = 2.5  # [m/s^2] used to slow down ahead of turns and stops
    margin: float = 0.3  # clearance added to both cars' half-widths across the route [m]
    min_gap: float = 3.0  # IDM jam distance [m]
    time_gap: float = 1.0  # IDM time headway [s]
    PREDICTION = (0.0, 0.5, 1.0, 1.5)  # [s] look-ahead times for other vehicles' positions

    def __call__(self, env: TownEnv) -> np.ndarray:
        """``[acceleration, steering]`` (steering positive = left) for the current state of ``env``."""
        return np.array([self._acceleration(env), self.steering(env)])

    def steering(self, env: TownEnv) -> float:
        """Steering from the route curvature ahead plus feedback on lateral and heading error."""
        ego, route = env.ego, env.route
        sample = env.route_sample
        preview = min(len(route.s) - 1, sample + int(self.preview / SPACING))
        # highway-env's car moves along heading + slip angle; on the reference path the slip is set by the path
        # curvature (taking it from the last command instead closes an unstable loop through the steering)
        slip = float(np.arcsin(np.clip(route.curvature[preview] * ego.LENGTH / 2, -1.0, 1.0)))
        heading_error = float(wrap_angle(ego.heading + slip - route.heading[sample]))
        right_error = -env.lateral_offset  # highway-env sign: positive = right of the route
        # path-frame error dynamics e_y'' = kappa - kappa_ref; gains place a double pole at 1 / settle_distance
        omega = 1.0 / self.settle_distance
        curvature = route.curvature[preview] - omega * omega * right_error - 2.0 * omega * np.sin(heading_error)
        # highway-env bicycle: heading rate = v sin(beta) / (L/2), beta = atan(tan(delta) / 2)
        beta = np.arcsin(np.clip(curvature * ego.LENGTH / 2, -1.0, 1.0))
        return -float(np.arctan(2.0 * np.tan(beta)))  # world sign: positive = left

    def _acceleration(self, env: TownEnv) -> float:
        ego, route, cfg = env.ego, env.route, env.config
        speed = float(ego.speed)
        horizon = speed * speed / (2 * self.comfort_decel) + 10.0
        lo = env.route_sample
        hi = min(len(route.s), lo + int(horizon / SPACING) + 2)
        ds = np.maximum(route.s[lo:hi] - env.progress, 0.0)
        v_curve = curve_speed(route.curvature[lo:hi], cfg.cruise_speed, cfg.max_lateral_accel)
        target = float(np.min(np.sqrt(v_curve**2 + 2 * self.comfort_decel * ds)))
        if not env.auto_extend_route:  # stop at the destination
            remaining = max(route.length - env.progress - 1.0, 0.0)
            target = min(target, float(np.sqrt(2 * self.comfort_decel * remaining)))
        acc = self.speed_gain * (min(target, cfg.cruise_speed) - speed)
        gap, other_speed = self._leader(env, lo, hi)
        if gap is not None:
            closing = speed - other_speed
            desired = self.min_gap + speed * self.time_gap + speed * closing / (2 * np.sqrt(3.0 * 5.0))
            acc = min(acc, 3.0 * (1.0 - (max(desired, 0.0) / max(gap, 0.1)) ** 2))
        return acc

    def _leader(self, env: TownEnv, lo: int, hi: int) -> tuple[float | None, float]:
        """Bumper gap to, and along-route speed of, the nearest thing in the route corridor ahead.

        Other vehicles are also extrapolated over the next ``PREDICTION`` seconds, so the ego yields to
        traffic about to cross its path at a junction (there are no right-of-way rules).
        """
        ego, route = env.ego, env.route
        reach = route.s[hi - 1] - env.progress + 10.0
        points = route.points[lo:hi]
        best, best_speed = None, 0.0
        for other in env.road.vehicles + env.road.objects:
            if other is ego or not other.collidable:
                continue
            if np.hypot(*(other.position - ego.position)) > reach:
                continue
            moving = other.speed > 0.1
            times = self.PREDICTION if moving else (0.0,)
            for t in times:
                position = other.position + other.velocity * t
                d2 = np.sum((points - position) ** 2, axis=1)
                i = int(np.argmin(d2))
                corridor = ego.WIDTH / 2 + half_extent_across(other, route.heading[lo + i]) + self.margin
                if d2[i] > corridor**2:
                    continue
                gap = route.s[lo + i] - env.progress - (ego.LENGTH + other.LENGTH) / 2
                if gap < -1.0:
                    continue  # beside or behind
                along = float(other.speed * np.cos(other.heading - route.heading[lo + i]))
                if t > 0:
                    along = min(along, 0.0) if abs(along) < 0.5 * other.speed else along  # crossing: stop short
                if best is None or gap < best:
                    best, best_speed = float(gap), along
                break
        return best, best_speed


def route_pace(route, cruise_speed: float, max_lateral_accel: float,  # noqa: ANN001 - a sim.route.Route
               comfort_decel: float = RouteAutopilot.comfort_decel) -> np.ndarray:
    """Seconds the autopilot takes from the route start to each route sample (``[N]``, non-decreasing).

    Its speed plan without traffic: the curve speed limit of every sample ahead, reached by braking at
    ``comfort_decel`` (:meth:`RouteAutopilot._acceleration`); the time to accelerate back is left out. So a
    goal "1.5 s ahead" means what it meant in the collected data, where the car slows into turns.
    """
    limit = curve_speed(route.curvature, cruise_speed, max_lateral_accel)
    # backward pass: v(s)^2 <= v(s')^2 + 2 a (s' - s) for every s' ahead
    speed = limit.copy()
    for i in range(len(speed) - 2, -1, -1):
        speed[i] = min(speed[i], np.sqrt(speed[i + 1] ** 2 + 2 * comfort_decel * (route.s[i + 1] - route.s[i])))
    step = np.diff(route.s) / np.maximum(0.5 * (speed[1:] + speed[:-1]), 0.1)
    return np.concatenate([[0.0], np.cumsum(step)])


@dataclass
class LaneRecovery:
    """Wraps an autopilot; now and then replaces its steering with a constant random angle for a short window.

    ``windows`` records each perturbation: ``t_start`` / ``t_end`` of the replaced steering, ``t_recovered``
    when the autopilot had brought the car back (|offset| < ``settle_offset``), and the angle used.
    """

    autopilot: RouteAutopilot
    rng: np.random.Generator
    # frequent and strong enough that off-centre states are common in the data (14-23 % of frames more than
    # 0.3 m off, against 2 % before): a policy trained on near-perfect driving never sees the states its own drift leads to
    mean_interval: float = 2.0  # [s] between perturbations (exponential), after ``refractory`` seconds
    refractory: float = 1.0  # [s] after the car is back in the lane centre
    duration: tuple[float, float] = (0.4, 0.9)  # [s]
    steer: tuple[float, float] = (0.06, 0.2)  # |replacement steering| [rad]
    settle_offset: float = 0.3  # [m]
    junction_clearance: float = 12.0  # no perturbation this close before / inside a junction [m]
    windows: list[dict] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._next = 2.0 + float(self.rng.exponential(self.mean_interval))  # the first one after 2 s at least
        self._active: dict | None = None

    def __call__(self, env: TownEnv) -> np.ndarray:
        """Autopilot command, with the steering replaced while a perturbation window is open."""
        command = self.autopilot(env)
        t = env.time
        window = self._active
        if window is not None:
            if t < window["t_end"]:
                command[1] = window["steer"]
            elif abs(env.lateral_offset) < self.settle_offset:
                window["t_recovered"] = t
                self._active = None
                self._next = t + self.refractory + float(self.rng.exponential(self.mean_interval))
        elif t >= self._next and self._clear_of_junctions(env):
            duration = float(self.rng.uniform(*self.duration))
            angle = float(self.rng.uniform(*self.steer) * self.rng.choice([-1.0, 1.0]))
            self._active = {"t_start": t, "t_end": t + duration, "t_recovered": None, "steer": angle}
            self.windows.append(self._active)
            command[1] = angle
        return command

    def _clear_of_junctions(self, env: TownEnv) -> bool:
        route = env.route
        k = int(route.lane_of_sample[env.route_sample])
        if route.town.lane_info[route.lanes[k]].kind != "road":
            return False
        if env.progress - route.lane_start[k] < 3.0 and k > 0 and \
                route.town.lane_info[route.lanes[k - 1]].kind == "connector":
            return False
        for j in range(k + 1, len(route.lanes)):
            if route.town.lane_info[route.lanes[j]].kind == "connector":
                return route.lane_start[j] - env.progress > self.junction_clearance
        return True
