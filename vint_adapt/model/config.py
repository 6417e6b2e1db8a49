"""The ViNT architecture arguments, its freezable parameter groups and its LoRA settings and target groups:
light to import (the Hydra schema extends them; :mod:`vint_adapt.lora` applies them with peft)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List

ARCHITECTURES: tuple[str, ...] = ("vint", "gnm")  # backbone.arch (vint_adapt/model/vint.py, gnm.py)

# camera frames (height, width): the released model's 85x64 input (vint.yaml image_size: [85, 64], width first)
IMAGE_SIZE: tuple[int, int] = (64, 85)

# task.freeze groups -> the parameter-name prefixes each one freezes
FREEZE_GROUPS: dict[str, tuple[str, ...]] = {
    "obs_encoder": ("obs_encoder",),
    "goal_encoder": ("goal_encoder",),
    "transformer": ("decoder.positional_encoding", "decoder.sa_decoder"),
    "heads": ("compress_obs_enc", "decoder.output_layers", "dist_predictor", "action_predictor"),
    # everything but the goal adapter (goal_encoder + compress_goal_enc): adapter-only training
    "backbone": ("obs_encoder", "compress_obs_enc", "decoder", "dist_predictor", "action_predictor"),
}


@dataclass
class ViNTConfig:
    """Constructor arguments of :class:`~vint_adapt.ViNT` (the official names; defaults are the released model's)."""

    context_size: int = 5
    len_traj_pred: int = 5
    learn_angle: bool = True
    obs_encoder: str = "efficientnet-b0"
    obs_encoding_size: int = 512
    late_fusion: bool = False
    mha_num_attention_heads: int = 4
    mha_num_attention_layers: int = 4
    mha_ff_dim_factor: int = 4


# ------------------------------------------------------------------------------------------------ LoRA
_BLOCK_CONVS = r"_blocks\.\d+\.(?:_expand_conv|_project_conv|_se_reduce|_se_expand)"
TARGET_GROUPS: dict[str, str] = {
    "attention": r"decoder\.sa_decoder\.layers\.\d+\.self_attn",
    "feedforward": r"decoder\.sa_decoder\.layers\.\d+\.linear[12]",
    "compress": r"compress_(?:obs|goal)_enc",
    "mlp": r"decoder\.output_layers\.\d+",
    "predictors": r"(?:dist|action)_predictor\.0",
    "conv": rf"(?:obs|goal)_encoder\.(?:_conv_stem|_conv_head|{_BLOCK_CONVS})",
}
"""Named target groups: regexes ``re.fullmatch``-ed against ``ViNT.named_modules()`` names."""

DEFAULT_TARGETS: tuple[str, ...] = ("attention", "feedforward", "compress", "mlp")


@dataclass
class LoraSettings:
    """LoRA hyper-parameters: ``apply_lora(model, **asdict(settings))`` (the ``lora`` config schema extends them).

    ``targets``: group names of :data:`TARGET_GROUPS` and/or module-name regexes (``re.fullmatch``).
    ``conv``: also adapt the EfficientNet convolutions (the ``conv`` group).
    ``modules_to_save``: exact module names trained in full and saved with the adapter (e.g. a new goal
    adapter: ``["goal_encoder", "compress_goal_enc"]``).
    ``dropout`` acts on the Linear / conv adapters; peft's attention adapter is applied as a merged weight,
    so it has no input dropout.
    """

    rank: int = 8
    alpha: float = 16.0
    dropout: float = 0.0
    targets: List[str] = field(default_factory=lambda: list(DEFAULT_TARGETS))
    conv: bool = False
    modules_to_save: List[str] = field(default_factory=list)
