"""The highway-env driving domain: generated towns, egocentric camera env, autopilot and data collection.

Importing this package registers the gymnasium id ``vint_adapt/Town-v0`` (lazily: the env module itself is
only imported by ``gymnasium.make``).
"""

import os as _os

# highway-env imports pygame when imported; "dummy" would make any pygame rendering return black frames
_os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")

import gymnasium as _gym  # noqa: E402

ENV_ID = "vint_adapt/Town-v0"

if ENV_ID not in _gym.registry:
    _gym.register(id=ENV_ID, entry_point="vint_adapt.sim.env:TownEnv")
