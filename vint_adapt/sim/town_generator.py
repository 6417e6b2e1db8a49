"""A seeded generator of source towns: many layouts and looks for pretraining, none with the held-out look.

``generated_town(i)`` is source town ``i`` of one fixed family: its layout (grid size, block lengths, dropped
roads, S-bends, lane width, turn radius), its look (road, ground and marking colours, ground texture, vehicle
colours), its camera scale, speed and traffic are all drawn from a generator seeded by ``i`` alone, so town
``i`` is the same on every machine. Runs name them like any town: ``generated:7`` is one town and, in
``data.towns``, ``generated:0-39`` is forty (see :func:`expand_town_names`).

**The held-out rule.** The target / val / test family's look is blue-grey asphalt on snow-white ground. No
generated town comes near it: every generated ground is at most :data:`MAX_GROUND_BRIGHTNESS` bright (mean of
R, G, B; the held-out ground is 212) and every generated road colour is at least :data:`MIN_ROAD_DISTANCE`
RGB units away from every held-out road colour. :func:`outside_held_out_look` checks it, the generator
rejects and redraws any town that fails it, and a test checks it on many towns against ``conf/env``'s
target, val and test configs. Zero-shot numbers in those towns therefore measure generalisation to a new
look. Marking colours (white to yellow) are shared with the real world and are not held out.
"""

from __future__ import annotations

import colorsys
import re

import numpy as np

from vint_adapt.sim.towns import TownConfig

PREFIX = "generated"
FAMILY_SEED = 0x5EED_70E4  # the generator family; change it only to make a new family of towns
MAX_GROUND_BRIGHTNESS = 170.0  # mean RGB of every generated ground colour (held-out ground: 212)
MIN_ROAD_DISTANCE = 45.0  # RGB distance of every generated road colour from the held-out roads'
# the held-out family's road colour (conf/env/target.yaml, val.yaml, test.yaml); a test keeps them equal
HELD_OUT_ROADS = ((60, 68, 92),)
_NAME = re.compile(rf"^{PREFIX}:(\d+)(?:-(\d+))?$")

Color = tuple[int, int, int]


def _hsv(rng: np.random.Generator, hue: tuple[float, float], sat: tuple[float, float],
         val: tuple[float, float]) -> Color:
    h, s, v = rng.uniform(*hue), rng.uniform(*sat), rng.uniform(*val)
    return tuple(int(round(255 * c)) for c in colorsys.hsv_to_rgb(h % 1.0, s, v))  # type: ignore[return-value]


# ground families: (hue, saturation, value) ranges; values stay low enough for MAX_GROUND_BRIGHTNESS
GROUNDS = {
    "grass": ((0.22, 0.36), (0.35, 0.7), (0.3, 0.6)),
    "dry_grass": ((0.12, 0.2), (0.35, 0.6), (0.45, 0.72)),
    "dirt": ((0.05, 0.11), (0.3, 0.6), (0.25, 0.55)),
    "sand": ((0.09, 0.14), (0.25, 0.45), (0.55, 0.75)),
    "gravel": ((0.0, 1.0), (0.0, 0.12), (0.3, 0.62)),
    "moss": ((0.28, 0.45), (0.2, 0.45), (0.18, 0.4)),
}
ROADS = {
    "asphalt": ((0.0, 1.0), (0.0, 0.08), (0.15, 0.45)),
    "concrete": ((0.08, 0.16), (0.02, 0.12), (0.5, 0.72)),
    "brown": ((0.04, 0.1), (0.15, 0.35), (0.25, 0.45)),
}


def brightness(color: Color) -> float:
    """Mean of R, G and B."""
    return float(np.mean(color))


def rgb_distance(a: Color, b: Color) -> float:
    """Euclidean distance of two RGB colours."""
    return float(np.linalg.norm(np.subtract(a, b, dtype=np.float64)))


def outside_held_out_look(town: TownConfig, held_out_roads: tuple[Color, ...] = HELD_OUT_ROADS) -> bool:
    """Whether ``town``'s look obeys the held-out rule (module doc): dark enough ground, a road colour far
    from every held-out road."""
    return brightness(town.offroad_color) <= MAX_GROUND_BRIGHTNESS and all(
        rgb_distance(town.road_color, road) >= MIN_ROAD_DISTANCE for road in held_out_roads)


def _draw(rng: np.random.Generator, index: int) -> TownConfig:
    ground = GROUNDS[list(GROUNDS)[rng.integers(len(GROUNDS))]]
    road = ROADS[list(ROADS)[rng.integers(len(ROADS))]]
    marking_hue = rng.choice([0.0, 0.14])  # white-ish or yellow-ish paint
    edge = _hsv(rng, (0.1, 0.16), (0.0, 0.15), (0.85, 1.0))
    centre = edge if rng.random() < 0.5 else _hsv(rng, (marking_hue - 0.02, marking_hue + 0.02),
                                                   (0.0, 0.8) if marking_hue else (0.0, 0.1), (0.85, 1.0))
    lane_width = float(rng.uniform(3.0, 4.3))
    return TownConfig(
        name=f"{PREFIX}_{index}",
        role="source",
        grid=(int(rng.integers(3, 6)), int(rng.integers(3, 5))),
        block_length=float(rng.uniform(48.0, 75.0)),
        block_jitter=float(rng.uniform(0.1, 0.3)),
        drop_roads=float(rng.uniform(0.0, 0.2)),
        lane_width=lane_width,
        turn_radius=float(max(rng.uniform(6.5, 11.0), lane_width / 2 + 1.5)),
        curvature=float(rng.uniform(0.0, 0.8)),
        bend_angle=float(rng.uniform(0.3, 0.65)),
        road_color=_hsv(rng, *road),
        offroad_color=_hsv(rng, *ground),
        lane_line_color=edge,
        centre_line_color=centre,
        texture=float(rng.uniform(4.0, 16.0)),
        vehicle_color=_hsv(rng, (0.0, 1.0), (0.3, 0.9), (0.4, 0.95)),
        ego_color=_hsv(rng, (0.0, 1.0), (0.5, 1.0), (0.7, 1.0)),
        obstacle_color=_hsv(rng, (0.0, 1.0), (0.3, 0.9), (0.2, 0.8)),
        cruise_speed=float(rng.uniform(6.0, 11.0)),
        max_lateral_accel=float(rng.uniform(2.0, 3.0)),
        camera_scale=float(rng.uniform(0.3, 0.55)),
        traffic_vehicles=int(rng.integers(0, 8)),
        parked_obstacles=int(rng.integers(0, 10)),
        layout_seed=int(rng.integers(2**31)),
    )


def generated_town(index: int) -> TownConfig:
    """Source town ``index`` (>= 0) of the generated family: the same config on every machine."""
    if index < 0:
        raise ValueError(f"generated town index must be >= 0, got {index}")
    rng = np.random.default_rng([FAMILY_SEED, int(index)])
    while True:  # rejection keeps the held-out look out; a few draws at most
        town = _draw(rng, index)
        if outside_held_out_look(town):
            return town


def parse_generated(name: str) -> range | None:
    """The indices a ``generated:<i>`` or ``generated:<first>-<last>`` name stands for; None for other names."""
    match = _NAME.match(str(name).strip())
    if not match:
        if str(name).startswith(f"{PREFIX}:"):
            raise ValueError(f"bad generated-town name '{name}': use {PREFIX}:<i> or {PREFIX}:<first>-<last>")
        return None
    first = int(match.group(1))
    last = int(match.group(2)) if match.group(2) is not None else first
    if last < first:
        raise ValueError(f"bad generated-town range '{name}': {last} < {first}")
    return range(first, last + 1)


def expand_town_names(towns: list) -> list:
    """``data.towns`` with every ``generated:<first>-<last>`` range replaced by one name per town."""
    expanded = []
    for town in towns:
        indices = parse_generated(town) if isinstance(town, str) else None
        expanded.extend([f"{PREFIX}:{i}" for i in indices] if indices is not None and len(indices) > 1 else [town])
    return expanded
