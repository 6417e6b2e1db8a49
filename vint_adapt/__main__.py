"""``python -m vint_adapt task=<recipe> [overrides]``: the Hydra entry point of every job."""

from __future__ import annotations

import os
from pathlib import Path

import hydra
from omegaconf import DictConfig

from vint_adapt.config import register_configs

CONF_DIR = str(Path(__file__).resolve().parent.parent / "conf")

register_configs()


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def main(cfg: DictConfig) -> float | None:
    """Run the job the ``task`` recipe describes; returns the validation loss for sweepers."""
    os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
    os.environ.setdefault("WANDB_MODE", cfg.logger.wandb_mode)
    from vint_adapt.app import run

    summary = run(cfg)
    return summary.get("metrics", {}).get("val_total_loss") if isinstance(summary, dict) else None


if __name__ == "__main__":
    main()
