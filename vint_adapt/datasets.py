"""Where a run's driving data comes from: cached town collections, sub-sampled for data-size sweeps."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from omegaconf import OmegaConf

from vint_adapt.data.trajectory import Trajectory

log = logging.getLogger(__name__)


def town_dataset_dir(cache_dir: str | Path, town: Any, hours: float, seed: int) -> Path:
    """The cache folder of a collected town dataset: one per town config (its fingerprint, so an edited town or
    another camera is collected afresh), size, seed and collector version."""
    from vint_adapt.sim.collect import COLLECTOR_VERSION

    return Path(cache_dir) / "datasets" / f"{town.name}_{hours:g}h_seed{seed}_v{COLLECTOR_VERSION}_{town.fingerprint()}"


def ensure_town_dataset(cache_dir: str | Path, town: Any, hours: float, seed: int, progress: bool = True,
                        camera: str | None = None) -> Path:
    """Return the town's dataset folder (seen through ``camera`` when given), collecting it first (with a
    message) when it is not cached."""
    from vint_adapt.sim.collect import collect_dataset
    from vint_adapt.sim.towns import resolve_town_config

    town = resolve_town_config(town, camera)
    root = town_dataset_dir(cache_dir, town, hours, seed)
    if not (root / "train" / "traj_names.txt").is_file():
        log.info("collecting %g h of driving in town '%s' (seed %d) into %s (cached)", hours, town.name, seed, root)
        collect_dataset(town, root, hours=hours, seed=seed, progress=progress)
    return root


def subsample(trajectories: Sequence[Trajectory], hours: float | None, fraction: float | None, seed: int) -> list[Trajectory]:
    """Keep whole trajectories, in a fixed seeded order, until ``hours`` of frames (or ``fraction``) is reached.

    Smaller selections are prefixes of larger ones, so a data-size sweep uses nested subsets.
    """
    trajectories = list(trajectories)
    if hours is None and fraction is None:
        return trajectories
    order = np.random.default_rng(seed).permutation(len(trajectories))
    if fraction is not None:
        if not 0 < fraction <= 1:
            raise ValueError(f"data.fraction must be in (0, 1], got {fraction}")
        keep = max(1, int(round(fraction * len(trajectories))))
        return [trajectories[i] for i in order[:keep]]
    available = sum(len(t) / t.fps for t in trajectories) / 3600.0
    if hours <= 0:
        raise ValueError(f"data.hours must be positive, got {hours}")
    if hours > available * 1.0001:
        raise ValueError(
            f"data.hours={hours:g} asks for more driving than the dataset holds ({available:.4g} h); "
            "raise data.pool_hours (a larger collection) or lower data.hours"
        )
    chosen, total = [], 0.0
    for i in order:
        if total >= hours * 3600.0:
            break
        chosen.append(trajectories[i])
        total += len(trajectories[i]) / trajectories[i].fps
    return chosen


def hours_of(trajectories: Sequence[Trajectory]) -> float:
    """Total driving time of ``trajectories`` in hours."""
    return float(sum(len(t) / t.fps for t in trajectories) / 3600.0)


def run_towns(cfg: Any) -> list[Any]:
    """The towns a training run collects and reads: ``data.towns`` (``generated:<first>-<last>`` ranges
    expanded), else the selected ``env`` (names or dicts)."""
    from vint_adapt.sim.town_generator import expand_town_names

    towns = [OmegaConf.to_container(t, resolve=True) if OmegaConf.is_config(t) else t for t in cfg.data.towns]
    towns = expand_town_names(towns)
    env = OmegaConf.to_container(cfg.env, resolve=True) if OmegaConf.is_config(cfg.env) else cfg.env
    return towns or [env]


def run_camera(cfg: Any) -> str | None:
    """The camera a training run's frames come from: ``data.camera``, else its towns' own (None for a user's
    ``data.root`` dataset). Towns with different cameras in one run are an error."""
    from vint_adapt.sim.towns import resolve_town_config

    if cfg.data.root:
        return cfg.data.camera
    cameras = {resolve_town_config(town, cfg.data.camera).camera for town in run_towns(cfg)}
    if len(cameras) > 1:
        raise ValueError(f"data.towns mix cameras {sorted(cameras)}: set data.camera=<one of them> for the run")
    return cameras.pop()


def load_run_data(cfg: Any) -> tuple[list[Trajectory], list[Trajectory], list[str]]:
    """Train and validation trajectories for a training run, plus the dataset folders they came from."""
    from vint_adapt.data.format import load_dataset

    image_size = tuple(cfg.data.image_size)
    cache = Path(cfg.paths.cache_dir)
    if cfg.data.root:
        roots = [Path(cfg.data.root)]
    else:
        roots = [
            ensure_town_dataset(cache, town, cfg.data.pool_hours, cfg.data.collect_seed, camera=cfg.data.camera)
            for town in run_towns(cfg)
        ]
    train, val = [], []
    for root in roots:
        kwargs = dict(
            metric_waypoint_spacing=cfg.data.metric_waypoint_spacing, image_size=image_size,
            cache_dir=cache / "frames",
        )
        train.extend(load_dataset(root, split="train", **kwargs))
        val.extend(load_dataset(root, split="test", **kwargs))
    train = subsample(train, cfg.data.hours, cfg.data.fraction, cfg.seed)
    return train, val, [str(r) for r in roots]
