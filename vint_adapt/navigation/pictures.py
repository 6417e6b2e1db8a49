"""Pictures of a topological map on its town: the graph, and an episode navigated over it.

:func:`map_picture` draws the town (flat colours) with the map's nodes (dots) and edges (traversal: grey,
shortcut: blue); given an episode of :class:`~vint_adapt.navigation.navigate.NavigationPolicy` it adds the
driven path (black), the localised node of every step (orange dots, joined in order: the localisation trace),
the path planned at the first step (green) and the goal node (red ring). An exploration episode
(:class:`~vint_adapt.navigation.explore.ExplorationPolicy`) gives its goal position instead (red ring) and where
ViNT grounded each chosen subgoal (blue rings).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw

from vint_adapt.atomic import save_image
from vint_adapt.evaluation.pictures import town_canvas
from vint_adapt.navigation.topomap import SHORTCUT, TopoMap

EDGE_COLORS = {"traversal": (150, 150, 150), SHORTCUT: (60, 110, 230)}


def map_picture(town: Any, topomap: TopoMap, path: str | Path, episode: dict[str, Any] | None = None,
                title: str = "") -> Path:
    """Write the map (and optionally one navigated episode) over the town as a PNG; returns its path."""
    image, draw, px = town_canvas(town)
    nodes = px(topomap.pose[:, :2]) if len(topomap) else []
    for source, target, _, kind in topomap.edges:
        draw.line([nodes[source], nodes[target]], fill=EDGE_COLORS.get(kind, (0, 0, 0)), width=1)
    for x, y in nodes:
        draw.ellipse([x - 1.5, y - 1.5, x + 1.5, y + 1.5], fill=(80, 80, 80))
    if episode is not None:
        driven = px(np.stack(episode["positions"]))
        if len(driven) > 1:
            draw.line(driven, fill=(0, 0, 0), width=2)
        if episode.get("first_plan"):
            planned = [nodes[n] for n in episode["first_plan"]]
            if len(planned) > 1:
                draw.line(planned, fill=(20, 170, 60), width=3)
        localised = [nodes[n] for n in episode.get("node", [])]
        if len(localised) > 1:
            draw.line(localised, fill=(255, 150, 0), width=1)
        for x, y in localised:
            draw.ellipse([x - 2.5, y - 2.5, x + 2.5, y + 2.5], fill=(255, 150, 0))
        for x, y in px(np.asarray(episode.get("estimates", []), dtype=float).reshape(-1, 2)):
            draw.ellipse([x - 3, y - 3, x + 3, y + 3], outline=(60, 110, 230), width=2)
        goal = [nodes[episode["goal_node"]]] if "goal_node" in episode else px(np.asarray(
            episode.get("goal_xy", []), dtype=float).reshape(-1, 2))
        for gx, gy in goal:
            draw.ellipse([gx - 8, gy - 8, gx + 8, gy + 8], outline=(220, 20, 20), width=3)
    if title:
        sheet = Image.new("RGB", (image.width, image.height + 18), (255, 255, 255))
        sheet.paste(image, (0, 18))
        ImageDraw.Draw(sheet).text((6, 3), title, fill=(0, 0, 0))
        image = sheet
    return save_image(image, path)
