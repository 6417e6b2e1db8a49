"""The ViNT architecture arguments and its freezable parameter groups, light to import (the Hydra schema
extends them)."""

from __future__ import annotations

from dataclasses import dataclass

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
