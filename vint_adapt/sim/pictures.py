"""Write a PNG map of each town (with one autopilot route drawn on it) and a strip of egocentric frames.

Usage: ``python -m vint_adapt.sim.pictures --out docs/ [--towns target test ...] [--camera forward]``, or
``python -m vint_adapt.sim.pictures --out docs/ --gallery generated:0-11 target`` for one row of frames per town.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw

from vint_adapt.atomic import save_image
from vint_adapt.sim.towns import CONF_DIR, Town, load_town_config, resolve_town_config

MAP_PIXELS = 900  # longest side of a map picture


def town_pictures(name: str, out: Path, frames: int = 16, every: int = 3, seed: int = 0,
                  camera: str | None = None) -> list[Path]:
    """Drive one route in town ``name``; write ``town_<name>.png`` (map + route) and ``frames_<name>.png``
    (``frames_<name>_<camera>.png`` when another ``camera`` than the town's own is asked for)."""
    from vint_adapt.sim.raster import rasterize

    config = load_town_config(name)
    env, shots = drive_frames(name, frames, every, seed, camera)
    x0, y0, x1, y1 = env.town.bounds
    # the overview is drawn without ground grain (it only bloats the PNG); the frame strip shows the real look
    flat = Town(dataclasses.replace(env.config, texture=0.0))
    raster = rasterize(flat, max(x1 - x0, y1 - y0) / MAP_PIXELS)
    image = Image.fromarray(raster.image)
    draw = ImageDraw.Draw(image)
    route = [tuple(p) for p in raster.to_pixels(env.route.points).tolist()]
    draw.line(route, fill=(230, 30, 30), width=3)
    for point, color in ((route[0], (20, 200, 20)), (route[-1], (230, 30, 30))):
        draw.ellipse([point[0] - 7, point[1] - 7, point[0] + 7, point[1] + 7], fill=color, outline=(0, 0, 0))
    cfg = env.config
    draw.text((10, 10), f"{cfg.name} ({cfg.role}); route: {', '.join(env.town.commands(env.route.lanes))}",
              fill=(0, 0, 0))
    out.mkdir(parents=True, exist_ok=True)
    suffix = f"_{camera}" if camera and camera != config.camera else ""
    map_path, strip_path = out / f"town_{name}.png", out / f"frames_{name}{suffix}.png"
    save_image(image, map_path)
    h, w = shots[0].shape[:2]
    cols, pad, zoom = 8, 4, 2
    rows = int(np.ceil(len(shots) / cols))
    strip = np.full((rows * (h + pad) + pad, cols * (w + pad) + pad, 3), 255, np.uint8)
    for k, shot in enumerate(shots):
        r, c = divmod(k, cols)
        strip[pad + r * (h + pad):pad + r * (h + pad) + h, pad + c * (w + pad):pad + c * (w + pad) + w] = shot
    save_image(Image.fromarray(strip).resize((strip.shape[1] * zoom, strip.shape[0] * zoom), Image.Resampling.NEAREST),
               strip_path)
    return [map_path, strip_path]


def drive_frames(name: str, count: int, every: int = 6, seed: int = 0,
                 camera: str | None = None) -> tuple[Any, list[np.ndarray]]:
    """The env and up to ``count`` camera frames (the first, then every ``every`` policy steps) of the autopilot
    driving a route in town ``name``."""
    from vint_adapt.sim.autopilot import RouteAutopilot
    from vint_adapt.sim.env import TownEnv

    env = TownEnv(resolve_town_config(load_town_config(name), camera), traffic=True, max_steps=None,
                  min_route_length=250.0)
    obs, _ = env.reset(seed=seed)
    autopilot, shots = RouteAutopilot(), [obs]
    for step in range(count * every):
        obs, _, terminated, _, _ = env.drive(autopilot)
        if (step + 1) % every == 0:
            shots.append(obs)
        if terminated or len(shots) >= count:
            break
    return env, shots


def gallery(names: list[str], out: Path, per_town: int = 3, zoom: int = 2) -> Path:
    """``gallery.png``: one row of frames per town (e.g. generated source towns, then the target for contrast)."""
    rows = [drive_frames(name, per_town + 1)[1][1:] for name in names]  # skip the standing start
    h, w = rows[0][0].shape[:2]
    pad = 4
    sheet = np.full((len(rows) * (h + pad) + pad, per_town * (w + pad) + pad, 3), 255, np.uint8)
    for r, shots in enumerate(rows):
        for c, shot in enumerate(shots):
            sheet[pad + r * (h + pad):pad + r * (h + pad) + h, pad + c * (w + pad):pad + c * (w + pad) + w] = shot
    out.mkdir(parents=True, exist_ok=True)
    path = out / "gallery.png"
    save_image(Image.fromarray(sheet).resize((sheet.shape[1] * zoom, sheet.shape[0] * zoom), Image.Resampling.NEAREST), path)
    return path


def main(argv: list[str] | None = None) -> None:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("docs"))
    parser.add_argument("--towns", nargs="*", default=sorted(p.stem for p in CONF_DIR.glob("*.yaml")))
    parser.add_argument("--camera", default=None, help="topdown | forward (default: each town's own)")
    parser.add_argument("--gallery", nargs="*", default=None,
                        help="instead: gallery.png with a row of frames per named town (generated:0-7 ranges work)")
    args = parser.parse_args(argv)
    if args.gallery is not None:
        from vint_adapt.sim.town_generator import expand_town_names

        print(gallery(expand_town_names(args.gallery), args.out))
        return
    for name in args.towns:
        for path in town_pictures(name, args.out, camera=args.camera):
            print(path)


if __name__ == "__main__":
    main()
