"""The camera driving environment: a highway-env ``Road`` in a generated town, seen through its camera
(:func:`vint_adapt.sim.camera.make_camera`: top-down or forward-facing).

Observation: ``uint8 [H, W, 3]`` egocentric frame (default 64 x 85), one per policy step. The simulation runs
at ``sim_hz`` (20 Hz) and a policy step lasts ``sim_hz // policy_hz`` simulation steps (5 at 4 Hz), so each
policy step simulates exactly 0.25 s. Action: ``[acceleration m/s^2, steering rad]`` with the steering sign of
the world frame (positive = left), held for the policy step; :meth:`TownEnv.drive` instead queries a
controller on every simulation step (the autopilot, or a waypoint follower during evaluation).

For evaluation the env exposes the planned route (:attr:`TownEnv.route_lanes`, :meth:`TownEnv.route_polyline`
in the world frame, :meth:`TownEnv.route_commands`), the ego pose in the world frame, the lateral offset from
the *route* lane, progress along the route, and collision / off-road flags (also in every step's ``info``).

With ``reroute=True`` a turn off the route is a detour, not a failure, as a satnav treats it: once the car is
outside the route lane and inside another lane of the town heading its way, the route becomes the shortest one
from that lane to the same goal lane. ``info["progress"]`` is then the first route's length minus the distance
still to drive (it falls after a wrong turn), ``info["route_length"]`` the first route's length, and
``info["reroutes"]`` counts the re-plans. Off-road and in-lane are measured against the current route.
"""

from __future__ import annotations

import os
from typing import Any, Callable

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")  # highway-env's viewer is never used, but be safe

import gymnasium as gym
import numpy as np
from highway_env.road.road import LaneIndex
from highway_env.vehicle.behavior import IDMVehicle
from highway_env.vehicle.kinematics import Vehicle
from highway_env.vehicle.objects import Obstacle

from vint_adapt.geometry import sim_to_world, wrap_angle
from vint_adapt.model.config import IMAGE_SIZE
from vint_adapt.sim import ENV_ID
from vint_adapt.sim.camera import make_camera
from vint_adapt.sim.roadnet import TownRoad
from vint_adapt.sim.route import Route
from vint_adapt.sim.towns import Town, TownConfig, get_town, resolve_town_config

MAX_STEERING = 0.6  # [rad]
ACCEL_RANGE = (-6.0, 3.0)  # [m/s^2]
ARRIVE_TOLERANCE = 2.0  # [m] before the route end


def half_extent_across(obj: Any, heading: float) -> float:
    """Half of a rectangular object's extent perpendicular to ``heading`` [m]."""
    rel = obj.heading - heading
    return abs(obj.LENGTH / 2 * np.sin(rel)) + abs(obj.WIDTH / 2 * np.cos(rel))


class EgoVehicle(Vehicle):
    """The controlled car: highway-env's kinematic bicycle, driven by raw (acceleration, steering) actions."""

    LENGTH = 4.5
    WIDTH = 1.9
    MAX_SPEED = 20.0


class TrafficVehicle(IDMVehicle):
    """IDM traffic whose leader is whatever is in a straight corridor just ahead, not only on its own lane.

    Junctions have no right-of-way rules, so crossing vehicles must count as leaders too; and highway-env's
    lane-based neighbour search scans every object on every step, which this replaces.
    """

    LENGTH = 4.5
    WIDTH = 1.9
    LOOK_AHEAD = 25.0  # [m] along the target lane
    CROSSING_AHEAD = 12.0  # [m] straight corridor for crossing vehicles
    CROSSING_CLOSE = 7.0  # [m] a stopped crossing vehicle nearer than this still blocks

    def act(self, action: Any = None) -> None:
        """Lane-following steering and IDM acceleration towards the corridor leader."""
        if self.crashed:
            return
        self.follow_road()
        steering = float(np.clip(self.steering_control(self.target_lane_index),
                                 -self.MAX_STEERING_ANGLE, self.MAX_STEERING_ANGLE))
        acc = self.acceleration(self, None)
        leader, distance = self._corridor_leader()
        if leader is not None:
            acc -= self.COMFORT_ACC_MAX * (self.desired_gap(self, leader) / max(distance, 0.1)) ** 2
        Vehicle.act(self, {"steering": steering, "acceleration": float(np.clip(acc, -self.ACC_MAX, self.ACC_MAX))})

    def step(self, dt: float) -> None:
        """Advance; hard braking stops the car rather than driving it backwards."""
        self.action["acceleration"] = max(float(self.action["acceleration"]), -self.speed / dt)
        super().step(dt)

    def on_state_update(self) -> None:
        """Traffic stays on its target lane, so take the lane from it instead of scanning the network."""
        self.lane_index = self.target_lane_index
        self.lane = self.road.network.get_lane(self.lane_index)

    def _corridor_leader(self) -> tuple[Any, float]:
        """Nearest object ahead on the target lane, or a vehicle crossing a short straight corridor ahead.

        Returns it and its centre distance (what highway-env's IDM gap parameters assume). Crossing vehicles
        only count while they move or are very close, so two cars waiting for each other never lock up.
        """
        c, s = np.cos(self.heading), np.sin(self.heading)
        lane = self.road.network.get_lane(self.target_lane_index)
        own_long = lane.local_coordinates(self.position)[0]
        best, best_distance = None, np.inf
        for other in self.road.vehicles + self.road.objects:
            if other is self or not other.collidable:
                continue
            dx, dy = other.position[0] - self.position[0], other.position[1] - self.position[1]
            if dx * dx + dy * dy > self.LOOK_AHEAD**2:
                continue
            corridor = self.WIDTH / 2 + half_extent_across(other, self.heading) + 0.2
            long, lat = lane.local_coordinates(other.position)
            along = long - own_long
            if not (0.0 < along and abs(lat) < corridor):
                along = dx * c + dy * s
                crossing = isinstance(other, Vehicle) and (other.speed > 0.5 or along < self.CROSSING_CLOSE)
                if not (crossing and 0.0 < along < self.CROSSING_AHEAD and abs(-dx * s + dy * c) < corridor):
                    continue
            if along < best_distance:
                best, best_distance = other, along
        return best, best_distance


class TownEnv(gym.Env):
    """Drive a route in a generated town from egocentric camera frames (see module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, town: TownConfig | str | dict = "target", image_size: tuple[int, int] = IMAGE_SIZE,
                 sim_hz: int = 20, policy_hz: int = 4, traffic: bool = True, max_steps: int | None = 1000,
                 min_route_length: float = 150.0, auto_extend_route: bool = False,
                 terminate_off_road: bool = True, reroute: bool = False, render_mode: str | None = None) -> None:
        if sim_hz % policy_hz:
            raise ValueError(f"sim_hz ({sim_hz}) must be a multiple of policy_hz ({policy_hz}); "
                             "otherwise each policy step simulates less time than it lasts")
        self.config: TownConfig = resolve_town_config(town)
        self.town: Town = get_town(self.config)
        self.camera = make_camera(self.town, image_size)
        self.sim_hz, self.policy_hz = sim_hz, policy_hz
        self.frame_skip = sim_hz // policy_hz
        self.dt = 1.0 / sim_hz
        self.traffic = traffic
        self.max_steps = max_steps
        self.min_route_length = min_route_length
        self.auto_extend_route = auto_extend_route
        self.terminate_off_road = terminate_off_road
        if reroute and auto_extend_route:
            raise ValueError("reroute needs a fixed goal; auto_extend_route has none")
        self.reroute = reroute
        self.render_mode = render_mode
        self.observation_space = gym.spaces.Box(0, 255, (self.camera.height, self.camera.width, 3), np.uint8)
        self.action_space = gym.spaces.Box(np.array([ACCEL_RANGE[0], -MAX_STEERING], np.float32),
                                           np.array([ACCEL_RANGE[1], MAX_STEERING], np.float32))
        self.road: TownRoad | None = None
        self.ego: EgoVehicle | None = None
        self.route: Route | None = None
        self._obs: np.ndarray | None = None

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Start a new episode. ``options``: ``route`` (lane indices), ``start_s`` (m), ``speed`` (m/s)."""
        super().reset(seed=seed)
        options = options or {}
        rng = self.np_random
        self.road = TownRoad(network=self.town.network, np_random=np.random.RandomState(int(rng.integers(2**31))))
        lanes = [tuple(i) for i in options["route"]] if options.get("route") else \
            self.town.random_route(rng, self.min_route_length)
        self.route = Route(self.town, lanes)
        self.first_route_length, self.reroutes = float(self.route.length), 0
        start_s = float(options.get("start_s", 0.0))
        position, heading = self.route.pose_at(start_s)
        speed = float(options.get("speed", self.config.cruise_speed))
        self.ego = EgoVehicle(self.road, position, heading, speed)
        self.road.vehicles.append(self.ego)
        hint = int(np.searchsorted(self.route.s, start_s))
        self.route_sample, self.progress, self.lateral_offset = self.route.project(self.ego.position, hint)
        self.steps, self.time = 0, 0.0
        if self.traffic:
            self._spawn_traffic(rng)
        self._obs = self._render()
        return self._obs, self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Hold ``[acceleration, steering (positive = left)]`` for one policy step."""
        action = np.clip(np.asarray(action, dtype=np.float64), self.action_space.low, self.action_space.high)
        return self.drive(lambda env: action)

    def drive(self, controller: Callable[[TownEnv], np.ndarray]) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One policy step, asking ``controller(env) -> [acceleration, steering]`` on every simulation step."""
        if self.ego is None:
            raise RuntimeError("call reset() before step()")
        start_progress = self.progress
        for _ in range(self.frame_skip):
            acc, steer = np.asarray(controller(self), dtype=np.float64)
            acc = float(np.clip(acc, *ACCEL_RANGE))
            acc = max(acc, -self.ego.speed / self.dt)  # brakes stop the car; they never drive it backwards
            # highway-env's positive steering turns right on its y-down map: flip to the world's convention
            self.ego.action = {"acceleration": acc, "steering": -float(np.clip(steer, -MAX_STEERING, MAX_STEERING))}
            self.road.act()
            self.road.step(self.dt)
            self.time += self.dt
            self._track()
            if self.ego.crashed:
                break
        self.steps += 1
        if self.traffic:
            self._maintain_traffic()
        self._obs = self._render()
        info = self._info()
        terminated = info["collision"] or info["arrived"] or (self.terminate_off_road and info["off_road"])
        truncated = self.max_steps is not None and self.steps >= self.max_steps and not terminated
        return self._obs, float(self.progress - start_progress), bool(terminated), bool(truncated), info

    def render(self) -> np.ndarray | None:
        """The current egocentric frame (``render_mode="rgb_array"``)."""
        return None if self._obs is None else self._obs.copy()

    # ------------------------------------------------------------------ evaluation API
    @property
    def route_lanes(self) -> list[LaneIndex]:
        """The planned route as highway-env lane indices."""
        return list(self.route.lanes)

    def route_polyline(self) -> np.ndarray:
        """Dense route centre line ``[N, 2]`` in the world frame (0.5 m spacing)."""
        return self.route.points_world()

    def route_commands(self) -> list[dict]:
        """Junctions along the route: command, choice flag and the [s_start, s_end) progress span."""
        return self.route.junction_spans()

    def ego_pose(self) -> tuple[np.ndarray, float]:
        """Ego position ``[2]`` and yaw in the world frame."""
        position, yaw = sim_to_world(self.ego.position, self.ego.heading)
        return position, float(yaw)

    def place_ego(self, position_sim: np.ndarray, heading_sim: float) -> None:
        """Put the ego at a pose (highway-env frame), keeping its speed, and track it on the route (probes)."""
        self.ego.position = np.asarray(position_sim, dtype=np.float64).copy()
        self.ego.heading = float(heading_sim)
        self._track()
        self._obs = self._render()

    @property
    def collided(self) -> bool:
        """Whether the ego has hit a vehicle or an obstacle."""
        return bool(self.ego.crashed)

    @property
    def off_road(self) -> bool:
        """Whether |lateral offset from the route lane| exceeds the town's limit."""
        return abs(self.lateral_offset) > self.config.lateral_limit

    @property
    def in_lane(self) -> bool:
        """Whether the ego's centre is within the route lane."""
        return abs(self.lateral_offset) <= self.config.lane_width / 2

    # ------------------------------------------------------------------ internals
    def _track(self) -> None:
        self.route_sample, self.progress, self.lateral_offset = self.route.project(self.ego.position, self.route_sample)
        if self.reroute and abs(self.lateral_offset) > self.config.lane_width / 2:
            self._reroute()
        if self.auto_extend_route and self.route.length - self.progress < 60.0:
            nxt = self.town.random_route(self.np_random, self.min_route_length,
                                         start=self.town.successors[self.route.lanes[-1]][
                                             int(self.np_random.integers(len(self.town.successors[self.route.lanes[-1]])))])
            self.route.extend(nxt)

    def _reroute(self) -> None:
        """The car has left the route lane: when it is inside another lane heading its way (not a lane of the
        route still ahead) from which the goal lane can be reached, that lane starts the route from now on."""
        index = self.road.network.get_closest_lane_index(self.ego.position, self.ego.heading)
        ahead = self.route.lanes[int(self.route.lane_of_sample[self.route_sample]):]
        if index in ahead or index not in self.town.successors:
            return
        lane = self.town.lane(index)
        along, lateral = lane.local_coordinates(self.ego.position)
        if abs(lateral) > self.config.lane_width / 2 or abs(wrap_angle(lane.heading_at(along) - self.ego.heading)) > np.pi / 2:
            return  # between lanes or on the opposite one: leaving the road, not turning
        lanes = self.town.shortest_route(index, self.route.lanes[-1])
        if not lanes:
            return  # no way on to the goal from there: the car stays off its route
        self.route, self.reroutes = Route(self.town, lanes), self.reroutes + 1
        self.route_sample, self.progress, self.lateral_offset = self.route.project(self.ego.position, 0)

    def _goal_progress(self) -> float:
        """Progress towards the goal [m]: along the route, or with ``reroute`` the first route's length minus
        what the current route has left."""
        if not self.reroute:
            return float(self.progress)
        return self.first_route_length - (float(self.route.length) - float(self.progress))

    def _info(self) -> dict[str, Any]:
        position, yaw = self.ego_pose()
        length = self.first_route_length if self.reroute else float(self.route.length)
        return {"position": position, "yaw": yaw, "speed": float(self.ego.speed), "progress": self._goal_progress(),
                "route_length": length, "reroutes": self.reroutes, "lateral_offset": float(self.lateral_offset),
                "in_lane": self.in_lane, "off_road": self.off_road, "collision": self.collided,
                "arrived": (not self.auto_extend_route) and self.progress >= self.route.length - ARRIVE_TOLERANCE,
                "time": self.time, "route_sample": int(self.route_sample)}

    def _render(self) -> np.ndarray:
        objects = [(v.position, v.heading, v.LENGTH, v.WIDTH, "ego" if v is self.ego else "vehicle")
                   for v in self.road.vehicles]
        objects += [(o.position, o.heading, o.LENGTH, o.WIDTH, "obstacle") for o in self.road.objects]
        return self.camera.render(self.ego.position, self.ego.heading, objects)

    def _spawn_traffic(self, rng: np.random.Generator) -> None:
        cfg, town = self.config, self.town
        taken = [self.ego.position]
        straight = [i for i in town.road_lanes if type(town.lane(i)).__name__ == "StraightLane"
                    and town.lane(i).length > 8.0]
        for _ in range(cfg.parked_obstacles):
            for _attempt in range(20):
                index = straight[int(rng.integers(len(straight)))]
                lane = town.lane(index)
                s = float(rng.uniform(2.0, lane.length - 2.0))
                position = lane.position(s, cfg.lane_width / 2 + 1.8)  # on the verge, clear of the lane
                if min(np.linalg.norm(position - p) for p in taken) > 12.0:
                    obstacle = Obstacle(self.road, position, lane.heading_at(s))
                    obstacle.LENGTH, obstacle.WIDTH = 4.2, 1.8
                    obstacle.diagonal = float(np.hypot(4.2, 1.8))
                    self.road.objects.append(obstacle)
                    taken.append(position)
                    break
        for _ in range(cfg.traffic_vehicles):
            for _attempt in range(20):
                index = town.road_lanes[int(rng.integers(len(town.road_lanes)))]
                lane = town.lane(index)
                s = float(rng.uniform(0.0, lane.length))
                position = lane.position(s, 0.0)
                if min(np.linalg.norm(position - p) for p in taken) > 20.0:
                    speed = float(cfg.cruise_speed * rng.uniform(0.6, 0.9))
                    vehicle = TrafficVehicle(self.road, position, lane.heading_at(s), speed, target_lane_index=index,
                                             target_speed=speed, enable_lane_change=False)
                    vehicle.route = town.random_route(rng, 100.0, start=index)
                    self.road.vehicles.append(vehicle)
                    taken.append(position)
                    break

    def _maintain_traffic(self) -> None:
        for vehicle in self.road.vehicles:
            if vehicle is self.ego:
                continue
            if vehicle.crashed:
                # pile-ups at junctions would block the town: crashed traffic is towed away
                vehicle.collidable = False
                vehicle.speed = 0.0
                continue
            if vehicle.route is not None and len(vehicle.route) <= 2:
                vehicle.route = vehicle.route + self.town.random_route(self.np_random, 100.0,
                                                                         start=self._next_of(vehicle.route[-1]))
        self.road.vehicles = [v for v in self.road.vehicles if v is self.ego or not v.crashed]

    def _next_of(self, index: LaneIndex) -> LaneIndex:
        successors = self.town.successors[tuple(index)]
        return successors[int(self.np_random.integers(len(successors)))]


def register_env() -> None:
    """Register :data:`ENV_ID` with gymnasium (idempotent)."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="vint_adapt.sim.env:TownEnv")


register_env()
