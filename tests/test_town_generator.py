"""Generated source towns: seeded, many distinct layouts and looks, never the held-out look, usable by name."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf

from vint_adapt.datasets import run_towns
from vint_adapt.sim.town_generator import (FAMILIES, HELD_OUT_GROUNDS, HELD_OUT_ROADS, MAX_GROUND_BRIGHTNESS,
                                           MIN_GROUND_DISTANCE, MIN_ROAD_DISTANCE, brightness, expand_town_names,
                                           generated_town, outside_held_out_look, parse_generated, rgb_distance)
from vint_adapt.sim.towns import get_town, load_town_config

HELD_OUT = [load_town_config(name) for name in ("target", "val", "test")]


def test_town_i_is_the_same_config_every_time_and_a_source_town():
    assert generated_town(7) == generated_town(7)
    assert generated_town(7) != generated_town(8)
    town = generated_town(3)
    assert town.role == "source" and town.name == "generated_3"
    assert load_town_config("generated:3") == town


def test_forty_towns_have_distinct_layouts_and_looks_and_all_drive():
    towns = [generated_town(i) for i in range(40)]
    layouts = {(t.grid, t.layout_seed, round(t.block_length, 3)) for t in towns}
    looks = {(t.road_color, t.offroad_color, t.lane_line_color) for t in towns}
    assert len(layouts) == 40 and len(looks) == 40
    assert len({t.grid for t in towns}) >= 4  # several grid sizes, not one layout re-seeded
    widths = [t.lane_width for t in towns]
    assert max(widths) - min(widths) > 0.8
    assert len({t.camera_scale for t in towns}) == 40
    rng = np.random.default_rng(0)
    for config in towns[:10]:
        town = get_town(config)  # builds, and has routes long enough for collection and evaluation
        assert town.route_length(town.random_route(rng, min_length=150.0)) >= 150.0


def test_the_shipped_backbones_source_towns_stay_as_they_were():
    # the shipped backbone's record names generated, bright and tinted 0-79; a change here would silently change
    # its source data (the fingerprints of the datasets it was trained on)
    indices = (0, 1, 7, 39, 40, 79)
    assert [generated_town(i).fingerprint() for i in indices] == [
        "6e95e016", "f764090f", "b9a8f623", "eb0cdc1d", "c53a09a5", "28e5fc85"]
    assert generated_town(7, "generated") == generated_town(7)
    assert [generated_town(i, "bright").fingerprint() for i in indices] == [
        "88ac6a79", "31484de0", "80091050", "1cf9ab9d", "cbb3406c", "676d2ba4"]
    assert [generated_town(i, "tinted").fingerprint() for i in indices] == [
        "be351ce1", "cbdfaa97", "01571d00", "6c87c3f2", "2066fb9f", "257adbb3"]


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_no_generated_town_has_the_held_out_look(family):
    # the rule's constants describe the real held-out configs
    assert set(HELD_OUT_ROADS) == {town.road_color for town in HELD_OUT}
    assert set(HELD_OUT_GROUNDS) == {town.offroad_color for town in HELD_OUT}
    assert not any(outside_held_out_look(town) for town in HELD_OUT)
    for i in range(500):
        town = generated_town(i, family)
        assert outside_held_out_look(town)
        assert brightness(town.offroad_color) <= FAMILIES[family].max_ground_brightness
        for held_out in HELD_OUT:
            assert rgb_distance(town.road_color, held_out.road_color) >= MIN_ROAD_DISTANCE
            assert rgb_distance(town.offroad_color, held_out.offroad_color) >= MIN_GROUND_DISTANCE


def test_the_bright_family_shows_the_contrast_the_first_family_lacks():
    first = [generated_town(i) for i in range(40)]
    bright = [generated_town(i, "bright") for i in range(40)]
    held_out_contrast = brightness(HELD_OUT_GROUNDS[0]) - brightness(HELD_OUT_ROADS[0])  # +140

    def contrast(town):
        return brightness(town.offroad_color) - brightness(town.road_color)

    assert all(brightness(t.offroad_color) <= MAX_GROUND_BRIGHTNESS for t in first)
    assert max(contrast(t) for t in first) < 90 < held_out_contrast
    assert all(contrast(t) > 40 for t in bright)  # every bright-family road is darker than its ground
    assert sum(contrast(t) >= held_out_contrast - 20 for t in bright) >= 10  # and many as much as the held out
    assert sum(brightness(t.offroad_color) > MAX_GROUND_BRIGHTNESS for t in bright) >= 20
    assert bright[3].name == "bright_3" and bright[3].role == "source"
    assert load_town_config("bright:3") == bright[3] != first[3]


def test_the_tinted_family_shows_colour_casts_and_yellow_edges():
    import colorsys

    tinted = [generated_town(i, "tinted") for i in range(40)]
    hues = [colorsys.rgb_to_hsv(*(c / 255 for c in t.offroad_color))[0] for t in tinted]
    assert np.histogram(hues, bins=6, range=(0, 1))[0].min() >= 2  # casts of every hue, not one palette
    yellow = [t for t in tinted if t.lane_line_color[2] < 0.6 * t.lane_line_color[0]]
    assert 10 <= len(yellow) <= 30  # painted edges in about half the towns
    assert not any(generated_town(i).lane_line_color[2] < 0.6 * generated_town(i).lane_line_color[0]
                   for i in range(40))  # which the first family never has


def test_names_and_ranges():
    assert parse_generated("generated:2-5") == ("generated", range(2, 6))
    assert parse_generated("bright:9") == ("bright", range(9, 10))
    assert parse_generated("target") is None
    assert expand_town_names(["target", "generated:0-2", {"name": "x"}, "bright:4-5"]) == [
        "target", "generated:0", "generated:1", "generated:2", {"name": "x"}, "bright:4", "bright:5"]
    cfg = OmegaConf.create({"data": {"towns": ["generated:0-39", "bright:0-9"]}, "env": None})
    assert len(run_towns(cfg)) == 50
    with pytest.raises(ValueError, match="unknown generated-town family 'dark'"):
        generated_town(0, "dark")
    for bad in ("generated:x", "generated:5-2", "generated:-1", "bright:1-"):
        with pytest.raises(ValueError, match="generated"):
            parse_generated(bad)
    with pytest.raises(ValueError, match="names 3 towns"):
        load_town_config("generated:0-2")
