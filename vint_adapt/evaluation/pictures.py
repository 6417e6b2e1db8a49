"""Evaluation pictures: the rollout map (routes, driven paths, failures) and an egocentric frame strip.

* :func:`rollout_picture` — the town map (flat colours) with, per episode, the route (thin, light) and the
  driven path (thick, one colour per episode), a start dot, and the end marked: a green ring for an arrival,
  a red cross for a collision, an orange cross for leaving the road, a grey square for a time-out.
* :func:`frame_strip` — up to ``max_frames`` egocentric frames of one episode, enlarged, with the policy's
  waypoints drawn (robot frame -> pixels through the camera geometry), as a PNG grid and an animated GIF.
* :func:`lateral_offset_picture` — the signed lateral offset along the route of one episode for several
  evaluations of the same episodes (e.g. the oracle and a learned policy), over the road pieces:
  ``python -m vint_adapt.evaluation.pictures --episode 0 --out offsets.png oracle=<eval dir> scratch=<eval dir>``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from PIL import Image, ImageDraw

from vint_adapt.atomic import save_figure, save_image
from vint_adapt.geometry import world_to_sim

MAP_PIXELS = 800
EPISODE_COLORS = [(30, 90, 230), (220, 120, 0), (150, 40, 190), (0, 160, 160), (200, 30, 120), (90, 140, 20),
                  (120, 80, 40), (20, 20, 20)]
FAILURE_COLORS = {"collision": (230, 20, 20), "off_road": (255, 140, 0), "timeout": (120, 120, 120)}


def _flat_raster(town: Any) -> Any:
    from vint_adapt.sim.raster import rasterize
    from vint_adapt.sim.towns import Town

    x0, y0, x1, y1 = town.bounds
    flat = Town(dataclasses.replace(town.config, texture=0.0)) if town.config.texture else town
    return rasterize(flat, max(x1 - x0, y1 - y0) / MAP_PIXELS)


def town_canvas(town: Any) -> tuple[Image.Image, ImageDraw.ImageDraw, Callable[[np.ndarray], list]]:
    """The town map in flat colours to draw on: (image, its drawer, world-frame points -> pixel tuples)."""
    raster = _flat_raster(town)
    image = Image.fromarray(raster.image).convert("RGB")

    def px(points_world: np.ndarray) -> list[tuple[float, float]]:
        sim = world_to_sim(np.asarray(points_world, dtype=np.float64).reshape(-1, 2), 0.0)[0]
        return [tuple(p) for p in raster.to_pixels(sim).tolist()]

    return image, ImageDraw.Draw(image), px


def rollout_picture(town: Any, traces: Sequence[Any], results: Sequence[Any], path: str | Path,
                    title: str = "") -> Path:
    """Write the rollout map PNG of a run (see module docstring); ``traces`` hold world-frame polylines."""
    image, draw, px = town_canvas(town)
    for k, trace in enumerate(traces):
        color = EPISODE_COLORS[k % len(EPISODE_COLORS)]
        light = tuple(int(0.4 * c + 0.6 * 255) for c in color)
        route = px(trace.route)
        if len(route) > 1:
            draw.line(route, fill=light, width=5)
        driven = px(trace.path)
        if len(driven) > 1:
            draw.line(driven, fill=color, width=2)
        sx, sy = driven[0]
        draw.ellipse([sx - 4, sy - 4, sx + 4, sy + 4], fill=color, outline=(0, 0, 0))
        ex, ey = driven[-1]
        if trace.arrived:
            draw.ellipse([ex - 7, ey - 7, ex + 7, ey + 7], outline=(20, 170, 20), width=3)
        elif trace.failure:
            fx, fy = px(trace.failure_position)[0] if trace.failure_position is not None else (ex, ey)
            fill = FAILURE_COLORS.get(trace.failure, (0, 0, 0))
            draw.line([(fx - 7, fy - 7), (fx + 7, fy + 7)], fill=fill, width=4)
            draw.line([(fx - 7, fy + 7), (fx + 7, fy - 7)], fill=fill, width=4)
        else:
            fill = FAILURE_COLORS["timeout"]
            draw.rectangle([ex - 5, ey - 5, ex + 5, ey + 5], outline=fill, width=3)
        draw.text((sx + 6, sy - 6), str(k), fill=(0, 0, 0))
    lines = [title] if title else []
    for k, result in enumerate(results):
        lines.append(f"ep {k} (seed {result.seed}): success {result.success:.2f}, in-lane {result.in_lane:.2f}, "
                     f"{result.failure or 'arrived'}")
    # the legend goes in a panel right of the map (never over it), as tall as it needs
    panel = 16 + 6 * max((len(s) for s in lines), default=0)
    sheet = Image.new("RGB", (image.width + panel, max(image.height, 12 + 12 * len(lines))), (255, 255, 255))
    sheet.paste(image, (0, 0))
    legend = ImageDraw.Draw(sheet)
    for i, line in enumerate(lines):
        legend.text((image.width + 8, 6 + 12 * i), line, fill=(0, 0, 0))
    image = sheet
    return save_image(image, path)


def _annotated(obs: np.ndarray, waypoints: np.ndarray | None, project: Callable[[np.ndarray], np.ndarray],
               zoom: int) -> Image.Image:
    h, w = obs.shape[:2]
    image = Image.fromarray(obs).resize((w * zoom, h * zoom), Image.Resampling.NEAREST)
    if waypoints is not None and len(waypoints):
        draw = ImageDraw.Draw(image)
        pix = project(np.vstack([np.zeros((1, 2)), waypoints])) * zoom
        pix = pix[np.all(np.isfinite(pix), axis=1)]  # a forward camera cannot see points beside or behind it
        if len(pix) > 1:
            draw.line([tuple(p) for p in pix.tolist()], fill=(0, 255, 0), width=2)
        for cx, cy in pix[1:].tolist():
            draw.ellipse([cx - 3, cy - 3, cx + 3, cy + 3], fill=(255, 0, 0), outline=(0, 0, 0))
    return image


def frame_strip(frames: Sequence[tuple[np.ndarray, np.ndarray | None]], project: Callable[[np.ndarray], np.ndarray],
                png_path: str | Path,
                gif_path: str | Path | None = None, max_frames: int = 16, zoom: int = 3, cols: int = 8) -> tuple[Path, Path | None]:
    """PNG grid (and GIF) of up to ``max_frames`` evenly spaced (frame, waypoints) pairs with waypoints drawn.

    ``project`` maps robot-frame metric points to the frame's (col, row) pixels (the camera's ``project``).
    """
    if not frames:
        raise ValueError("no frames to draw")
    picks = np.unique(np.linspace(0, len(frames) - 1, min(max_frames, len(frames))).round().astype(int))
    images = [_annotated(frames[i][0], frames[i][1], project, zoom) for i in picks]
    w, h = images[0].size
    pad = 4
    cols = min(cols, len(images))
    rows = int(np.ceil(len(images) / cols))
    sheet = Image.new("RGB", (cols * (w + pad) + pad, rows * (h + pad) + pad), (255, 255, 255))
    for k, image in enumerate(images):
        r, c = divmod(k, cols)
        sheet.paste(image, (pad + c * (w + pad), pad + r * (h + pad)))
    png_path = save_image(sheet, png_path)
    if gif_path is not None:
        gif_path = save_image(images[0], gif_path, save_all=True, append_images=images[1:], duration=250, loop=0)
    return png_path, gif_path


PIECE_SHADES = {"straight": "#ffffff", "curve": "#fde9c8", "junction": "#d8e6f7"}


def lateral_offset_picture(runs: Mapping[str, str | Path], episode: int, path: str | Path,
                           lane_width: float | None = None, body_half_width: float = 0.95) -> Path:
    """Plot the signed lateral offset (+ = left) against route progress of ``episode`` in each evaluation.

    ``runs`` maps a label to an evaluation folder holding ``lane_samples.npz``. The background shows the road
    piece of the first run's samples; dashed lines mark where the body leaves the lane (half the lane
    width minus ``body_half_width``, the car's half width when aligned with the lane) when ``lane_width`` is
    given.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vint_adapt.evaluation.runner import LANE_FILE, read_lane_samples
    from vint_adapt.sim.route import ROAD_PIECES

    if not runs:
        raise ValueError("give at least one evaluation folder")
    episodes = {}
    for label, folder in runs.items():
        samples = read_lane_samples(Path(folder) / LANE_FILE)
        if episode >= len(samples):
            raise ValueError(f"{folder}: episode {episode} not evaluated (it has {len(samples)} episodes)")
        episodes[label] = samples[episode]
    fig, ax = plt.subplots(figsize=(10, 3.2))
    first = next(iter(episodes.values()))
    progress, piece = first["progress"], first["piece"]
    edges = np.flatnonzero(np.diff(piece)) + 1
    for lo, hi in zip(np.r_[0, edges], np.r_[edges, len(piece)]):
        end = progress[min(hi, len(progress) - 1)]
        ax.axvspan(progress[lo], end, color=PIECE_SHADES[ROAD_PIECES[piece[lo]]], lw=0)
    for label, lane in episodes.items():
        ax.plot(lane["progress"], lane["offset"], lw=1.4, label=f"{label} (body in lane {lane['body_in'].mean():.2f})")
    if lane_width is not None:
        for sign in (-1, 1):
            ax.axhline(sign * (lane_width / 2 - body_half_width), color="k", ls="--", lw=0.8)
    ax.axhline(0.0, color="k", lw=0.5)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c, ec="0.6") for c in PIECE_SHADES.values()]
    lines, labels = ax.get_legend_handles_labels()
    ax.legend(lines + handles, labels + list(PIECE_SHADES), loc="upper center", bbox_to_anchor=(0.5, -0.18),
              ncol=min(4, len(labels) + len(handles)), fontsize=8, frameon=False)
    ax.set_xlabel("route progress [m]")
    ax.set_ylabel("lateral offset [m] (+ left)")
    ax.set_title(f"episode {episode}")
    path = save_figure(fig, path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: ``--episode N --out file.png [--lane-width W] label=<eval dir> ...`` (:func:`lateral_offset_picture`)."""
    import argparse

    parser = argparse.ArgumentParser(description="lateral offset along the route, several evaluations")
    parser.add_argument("runs", nargs="+", help="label=<evaluation folder with lane_samples.npz>")
    parser.add_argument("--episode", type=int, default=0)
    parser.add_argument("--out", required=True)
    parser.add_argument("--lane-width", type=float, default=None)
    args = parser.parse_args(argv)
    runs = {}
    for item in args.runs:
        label, sep, folder = item.partition("=")
        if not sep:
            parser.error(f"'{item}': give label=<evaluation folder>")
        runs[label] = folder
    print(lateral_offset_picture(runs, args.episode, args.out, args.lane_width))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
