"""Start a ViNT's EfficientNet encoders from other weights: ``backbone.encoder_init`` (issue 20).

The paper's adaptation table fine-tunes ViNT's architecture from several encoder initialisations (scratch,
ImageNet, SimCLR, VC-1) to ask whether navigation pretraining beats a generic visual representation. Choices:

* ``scratch``: the default random initialisation;
* ``simclr``: the encoder ``task=simclr`` trains on the source towns (its cached output, made on demand);
* ``file:<path>``: any local state_dict of the same EfficientNet (efficientnet_pytorch key names, e.g.
  ImageNet weights a user has; ``module.`` / ``obs_encoder.`` prefixes are stripped), a bare one or in the
  project's weights-only format. Nothing is downloaded.

The weights go into the observation encoder and, for the image goal encoder, into its EfficientNet too: its
stem sees the current frame and the goal stacked (6 channels), so it starts from the 3-channel stem repeated
over both and halved (two equal images then give the encoder's own response). The classifier (``_fc``) is
never used by ViNT and need not be in the file.
"""

from __future__ import annotations

from collections import OrderedDict
from pathlib import Path
from typing import TYPE_CHECKING, Mapping

if TYPE_CHECKING:  # the config check imports this module: torch loads only when weights do
    import torch
    from torch import nn

SCRATCH, SIMCLR, FILE_PREFIX = "scratch", "simclr", "file:"
STEM = "_conv_stem.weight"
UNUSED = ("_fc.",)  # the ImageNet classifier: in efficientnet_pytorch's networks, never run by ViNT


def check_encoder_init(value: str) -> str:
    """``value`` when it is a valid ``backbone.encoder_init``, else a ValueError naming the choices."""
    if value in (SCRATCH, SIMCLR) or (value.startswith(FILE_PREFIX) and len(value) > len(FILE_PREFIX)):
        return value
    raise ValueError(f"backbone.encoder_init must be '{SCRATCH}', '{SIMCLR}' or '{FILE_PREFIX}<path to an encoder "
                     f"state_dict>', got '{value}'")


def read_encoder_state(path: str | Path) -> "OrderedDict[str, torch.Tensor]":
    """An EfficientNet state_dict from ``path`` (project format or bare), prefixes stripped."""
    from vint_adapt.checkpoint import CheckpointError, load_checkpoint, load_official_checkpoint

    try:
        state = load_checkpoint(path)["state_dict"]
    except CheckpointError:
        state = load_official_checkpoint(path)  # a bare state_dict, read without executing anything
    for prefix in ("module.", "obs_encoder."):
        if state and all(key.startswith(prefix) for key in state):
            state = {key[len(prefix):]: value for key, value in state.items()}
    return OrderedDict(state)


def load_encoder(encoder: nn.Module, state: Mapping[str, torch.Tensor], source: str) -> None:
    """Load an EfficientNet state_dict into ``encoder`` key by key: every key but the classifier's must be
    there with its shape (a stem of other input channels is tiled over them, see the module docstring)."""
    from vint_adapt.checkpoint import CheckpointError

    own = encoder.state_dict()
    needed = [key for key in own if not key.startswith(UNUSED)]
    missing = [key for key in needed if key not in state]
    unexpected = [key for key in state if key not in own]
    if missing or unexpected:
        raise CheckpointError(f"{source}: not an encoder of this architecture: {len(missing)} missing key(s) "
                              f"{missing[:5]}, {len(unexpected)} unexpected key(s) {unexpected[:5]}")
    values = {key: state[key] for key in needed}
    stem = values[STEM]
    want = own[STEM].shape
    if stem.shape != want and stem.shape[1] > 0 and want[1] % stem.shape[1] == 0 and stem.shape[0] == want[0]:
        repeats = want[1] // stem.shape[1]
        values[STEM] = stem.repeat(1, repeats, 1, 1) / repeats
    wrong = [f"{key}: encoder {tuple(own[key].shape)}, file {tuple(v.shape)}" for key, v in values.items()
             if tuple(v.shape) != tuple(own[key].shape)]
    if wrong:
        raise CheckpointError(f"{source}: shape mismatch for {len(wrong)} key(s): " + "; ".join(wrong[:5]))
    encoder.load_state_dict(values, strict=False)


def init_encoders(model: nn.Module, path: str | Path) -> list[str]:
    """Load the encoder weights of ``path`` into ``model.obs_encoder`` and into an image goal encoder's
    EfficientNet; returns the names of the modules initialised."""
    from efficientnet_pytorch import EfficientNet

    state = read_encoder_state(path)
    done = []
    for name in ("obs_encoder", "goal_encoder"):
        encoder = getattr(model, name, None)
        if isinstance(encoder, EfficientNet):
            load_encoder(encoder, state, source=str(path))
            done.append(name)
    return done
