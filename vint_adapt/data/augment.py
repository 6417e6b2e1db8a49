"""Augmentation of training samples: colour transforms (per batch) and left-right mirroring (per sample).

Colour: one random colour transform per sample, applied alike to its context frames and its image goal.

Why: the towns differ in look (asphalt, ground and marking colours, brightness polarity). A backbone pretrained
on a few looks learns colour cues that do not carry over to an unseen one, and an adapted policy that steers
from those features leaves the road there (``results/README.md``). Randomising the look during pretraining makes
the geometry (edges, markings, road shape) the only stable cue.

A sample's transform, at ``strength`` s in [0, 1]: a random permutation of the RGB channels (with probability
s), an independent gain in ``[1 - s/2, 1 + s/2]`` and offset in ``[-s/4, s/4]`` per channel, a mix towards
grey with probability ``s/5``, and brightness inversion with probability ``s/4``. Frames stay uint8, so every
downstream path (normalisation, the goal encoder, the frame-stacking conventions) is unchanged.

Mirroring (:func:`mirror_item`, ``data.mirror``): the frames flipped left-right and the labels with them
(waypoints' lateral coordinate and heading negated, the goal mirrored by its task spec). Why: keeping a lane is
symmetric, but a policy trained on a few drives learns whatever lateral bias they hold (the scratch GPS policy
of session 15 sat 0.40 m right of the lane centre on the test town's straights); a mirrored twin of every
sample makes "centred" the only unbiased answer.
"""

from __future__ import annotations

import itertools
from typing import Any

import torch

_PERMUTATIONS = torch.tensor(list(itertools.permutations(range(3))))  # [6, 3]; row 0 is the identity
_GREY = torch.tensor([0.299, 0.587, 0.114])


def check_strength(strength: float, name: str = "data.colour_jitter") -> float:
    """``strength`` as a float, or a ValueError naming the setting ``name`` when it is outside [0, 1]."""
    if isinstance(strength, bool) or not isinstance(strength, (int, float)) or not 0.0 <= strength <= 1.0:
        raise ValueError(f"{name} must be a number in [0, 1], got {strength!r}")
    return float(strength)


def random_colour_transforms(batch_size: int, strength: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Per-sample affine colour maps ``(matrix [B, 3, 3], offset [B, 3])`` in 0..1 units, drawn from torch's
    global generator (which the training loop seeds per step, so a resumed run draws the same ones)."""
    strength = check_strength(strength)
    permute = torch.rand(batch_size) < strength
    choice = torch.where(permute, torch.randint(1, len(_PERMUTATIONS), (batch_size,)), 0)
    matrix = torch.eye(3)[_PERMUTATIONS[choice]]  # [B, 3, 3]: output channel i reads input channel perm[i]
    gains = 1.0 + strength * (torch.rand(batch_size, 3) - 0.5)
    matrix = gains[:, :, None] * matrix
    offset = strength * (torch.rand(batch_size, 3) - 0.5) / 2
    grey = (torch.rand(batch_size) < strength / 5)[:, None, None]
    grey_matrix = gains.mean(1)[:, None, None] * _GREY.expand(3, 3)  # every output channel = luminance
    matrix = torch.where(grey, grey_matrix, matrix)
    invert = (torch.rand(batch_size) < strength / 4)[:, None]
    matrix = torch.where(invert[:, :, None], -matrix, matrix)
    offset = torch.where(invert, 1.0 - offset, offset)
    return matrix, offset


def apply_colour_transforms(frames: torch.Tensor, matrix: torch.Tensor, offset: torch.Tensor) -> torch.Tensor:
    """Apply per-sample colour maps to uint8 stacked frames ``[B, 3k, H, W]``; returns uint8 of the same shape."""
    if frames.dtype != torch.uint8 or frames.dim() != 4 or frames.shape[1] % 3 != 0:
        raise ValueError(f"expected uint8 [B, 3k, H, W] frames, got {frames.dtype} {tuple(frames.shape)}")
    b, c, h, w = frames.shape
    x = frames.reshape(b, c // 3, 3, h * w).to(torch.float32) / 255.0
    y = torch.einsum("bij,bkjp->bkip", matrix.to(x.device), x) + offset.to(x.device)[:, None, :, None]
    return (y.clamp_(0.0, 1.0) * 255.0).round_().to(torch.uint8).reshape(b, c, h, w)


def mirror_item(item: dict[str, Any], task: Any, index_offset: int | None = None) -> dict[str, Any]:
    """The left-right mirror image of a dataset item (see the module docstring).

    ``obs`` (uint8 ``[3k, H, W]``) is flipped along its width; ``actions`` ``[H, 4]`` (x, y, cos, sin) or
    ``[H, 2]`` get y (and sin) negated; ``goal_pos`` its y; ``goal`` is mirrored by ``task.mirror_goal``.
    ``index_offset`` moves ``obs_index`` to the rows of the mirrored frames in a per-frame table (the frozen
    encoder's features of flipped frames, or just rows of their own, so shared-frame batches never mix a frame
    with its mirror image).
    """
    actions = item["actions"].clone()
    actions[:, 1] = -actions[:, 1]
    if actions.shape[1] == 4:
        actions[:, 3] = -actions[:, 3]
    goal_pos = item["goal_pos"].clone()
    goal_pos[1] = -goal_pos[1]
    out = dict(item, obs=torch.flip(item["obs"], dims=[-1]), actions=actions, goal_pos=goal_pos,
               goal=task.mirror_goal(item["goal"]))
    if "obs_index" in item:
        if index_offset is None:
            raise ValueError("a mirrored item with obs_index needs the mirrored frames' row offset")
        out["obs_index"] = item["obs_index"] + int(index_offset)
    return out


def colour_augment_batch(batch: dict[str, Any], strength: float,
                         groups: torch.Tensor | None = None) -> dict[str, Any]:
    """A training batch with its context frames, and its goal when that is an image, colour-augmented alike.

    ``strength`` 0 returns the batch unchanged. Non-image goals (positions, commands) pass through.
    ``groups`` [B] (e.g. each sample's trajectory) shares one transform among the samples of a group.
    """
    if strength == 0.0:
        return batch
    obs = batch["obs"]
    if groups is None:
        matrix, offset = random_colour_transforms(obs.shape[0], strength)
    else:
        ids, member = torch.unique(groups, return_inverse=True)
        matrix, offset = random_colour_transforms(len(ids), strength)
        matrix, offset = matrix[member], offset[member]
    out = dict(batch, obs=apply_colour_transforms(obs, matrix, offset))
    goal = batch.get("goal")
    if isinstance(goal, torch.Tensor) and goal.dtype == torch.uint8 and goal.dim() == 4:
        out["goal"] = apply_colour_transforms(goal, matrix, offset)
    return out
