"""The ViNT architecture arguments, light to import (the Hydra schema extends it)."""

from __future__ import annotations

from dataclasses import dataclass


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
