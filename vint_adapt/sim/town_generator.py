"""Seeded generators of source towns: many layouts and looks for pretraining, none with the held-out look.

``generated_town(i)`` is source town ``i`` of a fixed family: its layout (grid size, block lengths, dropped
roads, S-bends, lane width, turn radius), its look (road, ground and marking colours, ground texture, vehicle
colours), its camera scale, speed and traffic are all drawn from a generator seeded by the family and ``i``
alone, so town ``i`` is the same on every machine. Runs name them like any town: ``generated:7`` is one town
and, in ``data.towns``, ``generated:0-39`` is forty (see :func:`expand_town_names`).

**Families** (:data:`FAMILIES`). ``generated`` (the shipped backbone's source towns, session 14): grounds of
grass, dirt, sand, gravel and moss, all at most :data:`MAX_GROUND_BRIGHTNESS` bright (mean of R, G, B), so every
road is at most +84 darker than its ground. ``bright`` (session 19): pale sand, limestone, pale grass, salt and
light-dirt grounds (143-208 bright in towns 0-39) under dark roads (asphalt, brown, tar), +50 to +175 darker
than their ground: the contrast of the held-out family (+140), which the first family never shows and under
which the shipped backbone lost its lane (results/README.md, session 18). ``tinted`` (session 19): grounds and
roads of any hue, lightly to moderately saturated (grounds 0.3-0.95 in value, roads 0.1-0.45), and edge lines
of saturated yellow paint in half of its towns (white-ish in the others): colour casts and painted edges, which
neither family above shows. The families share every other draw. ``bright:0-39`` names forty of the second
family, ``tinted:0-39`` of the third.

**The held-out rule.** The target / val / test family's look is blue-grey asphalt on snow-white, blue-tinted
ground. No generated town comes near it: every generated road colour is at least :data:`MIN_ROAD_DISTANCE` and
every generated ground colour at least :data:`MIN_GROUND_DISTANCE` RGB units away from every held-out road and
ground colour. :func:`outside_held_out_look` checks it, the generators reject and redraw any town that fails it,
and a test checks it on many towns of each family against ``conf/env``'s target, val and test configs.
Zero-shot numbers in those towns therefore measure generalisation to a new look. Marking colours (white to
yellow) are shared with the real world and are not held out.
"""

from __future__ import annotations

import colorsys
import re
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vint_adapt.sim.towns import TownConfig

MAX_GROUND_BRIGHTNESS = 170.0  # mean RGB of every ground of the `generated` family (held-out ground: 212)
MIN_ROAD_DISTANCE = 45.0  # RGB distance of every generated road colour from the held-out roads'
MIN_GROUND_DISTANCE = 45.0  # RGB distance of every generated ground colour from the held-out grounds'
# the held-out family's road and ground colours (conf/env/target.yaml, val.yaml, test.yaml); a test keeps them equal
HELD_OUT_ROADS = ((60, 68, 92),)
HELD_OUT_GROUNDS = ((205, 210, 220),)
_NAME = re.compile(r"^([a-z_]+):(\d+)(?:-(\d+))?$")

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
# the `bright` family's grounds: pale and light, so a dark road lies far darker than its ground
BRIGHT_GROUNDS = {
    "pale_sand": ((0.09, 0.15), (0.15, 0.4), (0.78, 0.95)),
    "limestone": ((0.05, 0.16), (0.03, 0.15), (0.7, 0.92)),
    "pale_grass": ((0.18, 0.32), (0.15, 0.35), (0.68, 0.9)),
    "salt": ((0.0, 1.0), (0.0, 0.06), (0.62, 0.95)),
    "light_dirt": ((0.04, 0.1), (0.2, 0.4), (0.68, 0.85)),
}
ROADS = {
    "asphalt": ((0.0, 1.0), (0.0, 0.08), (0.15, 0.45)),
    "concrete": ((0.08, 0.16), (0.02, 0.12), (0.5, 0.72)),
    "brown": ((0.04, 0.1), (0.15, 0.35), (0.25, 0.45)),
}
# the `bright` family's roads: the dark part of ROADS, and tar
DARK_ROADS = {
    "asphalt": ROADS["asphalt"],
    "brown": ROADS["brown"],
    "tar": ((0.0, 1.0), (0.0, 0.1), (0.08, 0.22)),
}
# the `tinted` family's palettes: any hue, lightly to moderately saturated, dark to pale grounds and dark roads
TINTED_GROUNDS = {"tinted": ((0.0, 1.0), (0.05, 0.35), (0.3, 0.95))}
TINTED_ROADS = {"tinted": ((0.0, 1.0), (0.05, 0.3), (0.1, 0.45))}


def brightness(color: Color) -> float:
    """Mean of R, G and B."""
    return float(np.mean(color))


def rgb_distance(a: Color, b: Color) -> float:
    """Euclidean distance of two RGB colours."""
    return float(np.linalg.norm(np.subtract(a, b, dtype=np.float64)))


@dataclass(frozen=True)
class Family:
    """One generator of source towns: its name prefix, seed, ground and road palettes, brightest allowed ground
    and how often its edge lines are painted yellow."""

    prefix: str
    seed: int  # change it only to make a new family of towns
    grounds: dict
    roads: dict
    max_ground_brightness: float = 255.0
    yellow_edges: float = 0.0  # probability that the edge lines are saturated yellow paint (else white-ish)


FAMILIES = {family.prefix: family for family in (
    Family("generated", 0x5EED_70E4, GROUNDS, ROADS, MAX_GROUND_BRIGHTNESS),
    Family("bright", 0xB416_70E4, BRIGHT_GROUNDS, DARK_ROADS),
    Family("tinted", 0x7147_70E4, TINTED_GROUNDS, TINTED_ROADS, yellow_edges=0.5),
)}
PREFIX = "generated"  # the default family: the shipped backbone's source towns


def outside_held_out_look(town: TownConfig, held_out_roads: tuple[Color, ...] = HELD_OUT_ROADS,
                          held_out_grounds: tuple[Color, ...] = HELD_OUT_GROUNDS) -> bool:
    """Whether ``town``'s look obeys the held-out rule (module doc): a road colour far from every held-out
    road and a ground colour far from every held-out ground."""
    return all(rgb_distance(town.road_color, road) >= MIN_ROAD_DISTANCE for road in held_out_roads) and all(
        rgb_distance(town.offroad_color, ground) >= MIN_GROUND_DISTANCE for ground in held_out_grounds)


def _draw(rng: np.random.Generator, index: int, family: Family) -> TownConfig:
    ground = family.grounds[list(family.grounds)[rng.integers(len(family.grounds))]]
    road = family.roads[list(family.roads)[rng.integers(len(family.roads))]]
    marking_hue = rng.choice([0.0, 0.14])  # white-ish or yellow-ish paint
    if family.yellow_edges and rng.random() < family.yellow_edges:  # no draw for the families without
        edge = _hsv(rng, (0.11, 0.16), (0.5, 0.9), (0.85, 1.0))
    else:
        edge = _hsv(rng, (0.1, 0.16), (0.0, 0.15), (0.85, 1.0))
    centre = edge if rng.random() < 0.5 else _hsv(rng, (marking_hue - 0.02, marking_hue + 0.02),
                                                   (0.0, 0.8) if marking_hue else (0.0, 0.1), (0.85, 1.0))
    lane_width = float(rng.uniform(3.0, 4.3))
    return TownConfig(
        name=f"{family.prefix}_{index}",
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


def _family(prefix: str) -> Family:
    if prefix not in FAMILIES:
        raise ValueError(f"unknown generated-town family '{prefix}'; families: {sorted(FAMILIES)}")
    return FAMILIES[prefix]


def generated_town(index: int, family: str = PREFIX) -> TownConfig:
    """Source town ``index`` (>= 0) of a generated ``family`` (:data:`FAMILIES`): the same config on every
    machine."""
    if index < 0:
        raise ValueError(f"generated town index must be >= 0, got {index}")
    spec = _family(family)
    rng = np.random.default_rng([spec.seed, int(index)])
    while True:  # rejection keeps the held-out look out; a few draws at most
        town = _draw(rng, index, spec)
        if outside_held_out_look(town) and brightness(town.offroad_color) <= spec.max_ground_brightness:
            return town


class GeneratedNames(NamedTuple):
    """What a generated-town name stands for: its family and town indices."""

    family: str
    indices: range


def parse_generated(name: str) -> GeneratedNames | None:
    """The family and indices a ``<family>:<i>`` or ``<family>:<first>-<last>`` name stands for (``generated:3``,
    ``bright:0-39``); None for other names."""
    text = str(name).strip()
    prefix = text.split(":", 1)[0]
    if prefix not in FAMILIES:
        return None
    match = _NAME.match(text)
    if not match:
        raise ValueError(f"bad generated-town name '{name}': use {prefix}:<i> or {prefix}:<first>-<last>")
    first = int(match.group(2))
    last = int(match.group(3)) if match.group(3) is not None else first
    if last < first:
        raise ValueError(f"bad generated-town range '{name}': {last} < {first}")
    return GeneratedNames(prefix, range(first, last + 1))


def expand_town_names(towns: list) -> list:
    """``data.towns`` with every ``<family>:<first>-<last>`` range replaced by one name per town."""
    expanded = []
    for town in towns:
        names = parse_generated(town) if isinstance(town, str) else None
        if names is not None and len(names.indices) > 1:
            expanded.extend(f"{names.family}:{i}" for i in names.indices)
        else:
            expanded.append(town)
    return expanded
