"""Localisation replayed on a saved map, for several tracking settings side by side (no map rebuilt).

    python -m vint_adapt.navigation.replay <task=topomap folder> --checkpoint <model> \\
        --variants window belief belief:temperature=4,jump=0.05 [--every 4] [--drives <dataset>] [--out F]

Each variant (``window``, or ``belief`` with ``graph.belief_*`` settings after a colon, as ``key=value`` pairs)
localises every ``--every``-th frame of the drives the map was not built from (the test split of the collection
its ``settings.dataset`` names, as ``task=topomap`` replays them; or every drive of another collection of the
same town, ``--drives``) and is scored against their recorded poses by
:func:`~vint_adapt.navigation.localize.replay_localization`. Prints one line per variant; ``--out`` writes the
pooled figures as JSON. ``--checkpoint pixels`` scores nodes by their pixels instead of a distance head
(:mod:`vint_adapt.navigation.pixel_distance`): what the views alone tell apart.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

BELIEF_KEYS = {"candidates": int, "temperature": float, "jump": float}


def parse_variant(text: str) -> tuple[str, dict[str, Any]]:
    """``window`` | ``belief[:key=value,...]`` -> (tracking, belief keyword arguments); unknown keys are an error."""
    tracking, _, options = text.partition(":")
    settings: dict[str, Any] = {}
    for pair in filter(None, options.split(",")):
        key, _, value = pair.partition("=")
        if key not in BELIEF_KEYS or not value:
            raise ValueError(f"variant '{text}': '{pair}' is not one of {sorted(BELIEF_KEYS)}=<value>")
        settings[key] = BELIEF_KEYS[key](value)
    if settings and tracking != "belief":
        raise ValueError(f"variant '{text}': only belief tracking takes settings")
    return tracking, settings


def replay_variants(topomap_dir: str | Path, checkpoint: str, variants: list[str], every: int = 4,
                    radius: int = 4, drives: str | Path | None = None) -> dict[str, dict[str, Any]]:
    """Pooled localisation figures of each variant over the map's held-out drives, or over every drive of the
    dataset at ``drives`` (module docstring)."""
    from vint_adapt.config import GraphConfig
    from vint_adapt.data.format import load_dataset
    from vint_adapt.evaluation.runner import resolve_checkpoint
    from vint_adapt.navigation.belief import tracking_localizer
    from vint_adapt.navigation.localize import Localizer, pool_replays, replay_localization
    from vint_adapt.navigation.pixel_distance import PIXELS, PixelDistance
    from vint_adapt.navigation.topomap import load_topomap
    from vint_adapt.training.build import load_model

    topomap = load_topomap(topomap_dir)
    if drives is not None:
        replayed = load_dataset(drives, "train") + load_dataset(drives, "test")
    else:
        dataset = topomap.settings.get("dataset")
        if not dataset or not Path(dataset).is_dir():
            raise FileNotFoundError(f"{topomap_dir}: the map's collection ({dataset}) is not on this machine; "
                                    "rebuild the map with task=topomap, or give --drives <a collection of the town>")
        replayed = load_dataset(dataset, "test")
    if checkpoint == PIXELS:  # the no-model baseline (navigation/pixel_distance.py), from the steps a model
        # with the map's context would localise at (a replay starts once a full context is behind the car)
        context = topomap.settings.get("context_size")
        model = PixelDistance() if context is None else PixelDistance(context_size=int(context))
    else:
        model = load_model(resolve_checkpoint(checkpoint))
    parsed = [parse_variant(v) for v in variants]  # every variant checked before the first replay
    out = {}
    for text, (tracking, settings) in zip(variants, parsed):
        # the map records its node spacing (tracking_localizer reads it); the config's default otherwise
        localizer = tracking_localizer(Localizer(model, topomap, radius=radius), tracking, GraphConfig.node_every,
                                       **settings)
        out[text] = pool_replays([replay_localization(localizer, drive, every=every) for drive in replayed],
                                 topomap)
    return out


def main(argv: list[str] | None = None) -> None:
    """The command line (module docstring)."""
    from vint_adapt.atomic import write_json

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("topomap")
    parser.add_argument("--checkpoint", required=True, help="a model with image goals, or 'pixels': the no-model "
                        "baseline that compares the current frame's pixels with each node's image")
    parser.add_argument("--variants", nargs="+", default=["window", "belief"])
    parser.add_argument("--every", type=int, default=4, help="frames between localisations (4: once a second)")
    parser.add_argument("--radius", type=int, default=4, help="the window rule's hops (graph.radius)")
    parser.add_argument("--drives", help="a collection of the same town to replay whole (default: the map's "
                        "own collection's held-out drives)")
    parser.add_argument("--out")
    args = parser.parse_args(argv)
    figures = replay_variants(args.topomap, args.checkpoint, args.variants, args.every, args.radius, args.drives)
    for name, row in figures.items():
        print(f"{name:40s} within 2 nodes {row['within_2_nodes']:.3f}  within 10 m {row['within_10m']:.3f}  "
              f"median error {row['median_error_m']:.1f} m  backward jumps {row['backward_jumps']:.3f}  "
              f"({row['steps']} steps, {row['drives']} drives); on the map ({row['on_map']:.2f} of the steps): "
              f"within 2 nodes {row['on_map_within_2_nodes']:.3f}, median error {row['on_map_median_error_m']:.1f} m")
    if args.out:
        write_json(args.out, {"topomap": args.topomap, "checkpoint": args.checkpoint, "every": args.every,
                              "drives": args.drives, "variants": figures}, indent=1)


if __name__ == "__main__":
    main()
