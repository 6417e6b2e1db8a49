"""The ViNT backbone: checkpoint-exact with the official implementation, with a replaceable goal encoder."""

from __future__ import annotations

import math
from dataclasses import asdict
from typing import Any

import torch
import torch.nn.functional as F
from torch import nn

from vint_adapt.model.config import ViNTConfig
from vint_adapt.model.efficientnet import build_efficientnet, feature_dim, pooled_conv_features, pooled_features

DECODER_OUTPUT_LAYERS = (256, 128, 64, 32)
# the submodules that form the goal adapter: ViNT.set_goal_encoder replaces both together
GOAL_ADAPTER_MODULES = ("goal_encoder", "compress_goal_enc")


def waypoints_from_deltas(raw: torch.Tensor) -> torch.Tensor:
    """The action head's ``[B, H, 2 or 4]`` output as ViNT predicts it: position deltas summed to cumulative
    positions, and the (cos, sin) angle, when there, normalised to unit length."""
    xy = torch.cumsum(raw[:, :, :2], dim=1)
    if raw.shape[-1] == 2:
        return xy
    return torch.cat([xy, F.normalize(raw[:, :, 2:], dim=-1)], dim=-1)


class PositionalEncoding(nn.Module):
    """Fixed sinusoidal positional encoding added to the token sequence (buffer ``pos_enc``)."""

    def __init__(self, d_model: int, max_seq_len: int) -> None:
        super().__init__()
        position = torch.arange(max_seq_len, dtype=torch.float).unsqueeze(1)
        div_term = torch.exp(torch.arange(0, d_model, 2).float() * (-math.log(10000.0) / d_model))
        pos_enc = torch.zeros(max_seq_len, d_model)
        pos_enc[:, 0::2] = torch.sin(position * div_term)
        pos_enc[:, 1::2] = torch.cos(position * div_term)
        self.register_buffer("pos_enc", pos_enc.unsqueeze(0))

    def forward(self, tokens: torch.Tensor) -> torch.Tensor:
        """Add the encoding for the first ``tokens.shape[1]`` positions."""
        return tokens + self.pos_enc[:, : tokens.size(1), :]


class MultiLayerDecoder(nn.Module):
    """Pre-norm GELU Transformer over the tokens, then a ReLU MLP over the flattened sequence."""

    def __init__(self, embed_dim: int, seq_len: int, nhead: int, num_layers: int, ff_dim_factor: int) -> None:
        super().__init__()
        self.positional_encoding = PositionalEncoding(embed_dim, max_seq_len=seq_len)
        # The official code registers this template layer and deep-copies it into sa_decoder; it is never
        # run. It stays for checkpoint compatibility, frozen so it gets no gradient and DDP ignores it.
        self.sa_layer = nn.TransformerEncoderLayer(
            d_model=embed_dim,
            nhead=nhead,
            dim_feedforward=ff_dim_factor * embed_dim,
            activation="gelu",
            batch_first=True,
            norm_first=True,
        )
        self.sa_decoder = nn.TransformerEncoder(self.sa_layer, num_layers=num_layers, enable_nested_tensor=False)
        self.sa_layer.requires_grad_(False)
        widths = (embed_dim, *DECODER_OUTPUT_LAYERS)
        self.output_layers = nn.ModuleList([nn.Linear(seq_len * embed_dim, embed_dim)])
        self.output_layers.extend(nn.Linear(a, b) for a, b in zip(widths[:-1], widths[1:]))

    def forward(self, tokens: torch.Tensor) -> torch.Tensor:
        """Tokens [B, S, D] -> final representation [B, 32]."""
        x = self.sa_decoder(self.positional_encoding(tokens))
        x = x.reshape(x.shape[0], -1)
        for layer in self.output_layers:
            x = F.relu(layer(x))
        return x


class ViNT(nn.Module):
    """ViNT (Shah et al., CoRL 2023): P+1 observation tokens and one goal token -> distance and waypoints.

    ``forward(obs_img [B, 3(P+1), H, W], goal) -> (dist_pred [B, 1], action_pred [B, H, 4 or 2])``.
    Frames are ImageNet-normalised, oldest to current on channels. ``goal`` is whatever the goal encoder
    takes: a goal image [B, 3, H, W] for the default image encoder, a position, a command, ...
    Replace the goal modality with :meth:`set_goal_encoder`; the rest of the model is untouched.
    """

    def __init__(
        self,
        context_size: int = 5,
        len_traj_pred: int = 5,
        learn_angle: bool = True,
        obs_encoder: str = "efficientnet-b0",
        obs_encoding_size: int = 512,
        late_fusion: bool = False,
        mha_num_attention_heads: int = 4,
        mha_num_attention_layers: int = 4,
        mha_ff_dim_factor: int = 4,
        goal_encoder: nn.Module | None = None,
    ) -> None:
        super().__init__()
        self.config = ViNTConfig(
            context_size, len_traj_pred, learn_angle, obs_encoder, obs_encoding_size, late_fusion,
            mha_num_attention_heads, mha_num_attention_layers, mha_ff_dim_factor,
        )
        self.context_size = context_size
        self.len_traj_pred = len_traj_pred
        self.learn_angle = learn_angle
        self.num_action_params = 4 if learn_angle else 2
        self.obs_encoding_size = obs_encoding_size
        # Registration order below fixes the state_dict order, which must match the official checkpoints.
        self.obs_encoder = build_efficientnet(obs_encoder, in_channels=3)
        if goal_encoder is None:
            from vint_adapt.adapters.image import build as build_image_goal_encoder

            goal_encoder = build_image_goal_encoder(encoder=obs_encoder, late_fusion=late_fusion)
        self.goal_encoder = goal_encoder
        self.compress_obs_enc = self._compressor(feature_dim(self.obs_encoder))
        self.compress_goal_enc = self._compressor(goal_encoder.feature_dim)
        self.decoder = MultiLayerDecoder(
            embed_dim=obs_encoding_size,
            seq_len=context_size + 2,
            nhead=mha_num_attention_heads,
            num_layers=mha_num_attention_layers,
            ff_dim_factor=mha_ff_dim_factor,
        )
        self.dist_predictor = nn.Sequential(nn.Linear(DECODER_OUTPUT_LAYERS[-1], 1))
        self.action_predictor = nn.Sequential(
            nn.Linear(DECODER_OUTPUT_LAYERS[-1], len_traj_pred * self.num_action_params)
        )

    def _compressor(self, width: int) -> nn.Module:
        return nn.Identity() if width == self.obs_encoding_size else nn.Linear(width, self.obs_encoding_size)

    def set_goal_encoder(self, goal_encoder: nn.Module) -> None:
        """Swap the goal modality: install ``goal_encoder`` and a fresh ``compress_goal_enc`` for its width.

        ``goal_encoder(obs_current [B, 3, H, W], goal) -> [B, goal_encoder.feature_dim]``.
        """
        self.goal_encoder = goal_encoder
        self.compress_goal_enc = self._compressor(goal_encoder.feature_dim)

    def encode_observations(self, obs_img: torch.Tensor) -> torch.Tensor:
        """Observation tokens [B, P+1, D] from the stacked context frames [B, 3(P+1), H, W]."""
        batch = obs_img.shape[0]
        # Frames go through the encoder as one batch ordered frame-major, as the official model does.
        frames = torch.cat(torch.split(obs_img, 3, dim=1), dim=0)
        features = self.encode_frames(frames)
        return features.reshape(self.context_size + 1, batch, self.obs_encoding_size).transpose(0, 1)

    def encode_frames(self, frames: torch.Tensor) -> torch.Tensor:
        """Observation tokens [N, D] of N normalised frames [N, 3, H, W], each encoded on its own."""
        return self.compress_obs_enc(pooled_features(self.obs_encoder, frames))

    def goal_token(self, obs_current: torch.Tensor | None, goal: Any) -> torch.Tensor:
        """The goal token [B, 1, D] from the current frame [B, 3, H, W] (image goals look at it) and the goal."""
        token = self.compress_goal_enc(self.goal_encoder(obs_current, goal))
        return token.unsqueeze(1) if token.dim() == 2 else token

    def encode_goal(self, obs_img: torch.Tensor, goal: Any) -> torch.Tensor:
        """The goal token [B, 1, D] of the stacked context frames' current frame and the goal."""
        return self.goal_token(obs_img[:, 3 * self.context_size :], goal)

    def decode(self, tokens: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Tokens [B, P+2, D] -> (dist_pred [B, 1], action_pred [B, H, 4 or 2])."""
        final_repr = self.decoder(tokens)
        dist_pred = self.dist_predictor(final_repr)
        raw = self.action_predictor(final_repr).reshape(-1, self.len_traj_pred, self.num_action_params)
        return dist_pred, waypoints_from_deltas(raw)

    def forward(self, obs_img: torch.Tensor, goal: Any) -> tuple[torch.Tensor, torch.Tensor]:
        """Predict (temporal distance [B, 1], normalised cumulative waypoints [B, H, 4 or 2])."""
        tokens = torch.cat([self.encode_observations(obs_img), self.encode_goal(obs_img, goal)], dim=1)
        return self.decode(tokens)

    def forward_shared_frames(
        self, frames: torch.Tensor, context_index: torch.Tensor, goal: Any
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """:meth:`forward` for a batch whose context windows share frames (consecutive windows of a trajectory).

        ``frames`` [N, 3, H, W] are the batch's distinct normalised frames, each encoded once;
        ``context_index`` [B, P+1] picks every sample's context frames (oldest to current) among them. Dropout
        then acts per sample and frame, as in :meth:`forward`; in eval mode the outputs equal it.
        """
        from vint_adapt.model.feature_cache import forward_from_features

        features = pooled_conv_features(self.obs_encoder, frames)
        return forward_from_features(self, features[context_index], goal, frames[context_index[:, -1]])

    def decoder_mlp(self) -> list[nn.Linear]:
        """The Linear layers of the decoder's output MLP, each followed by a ReLU (:mod:`.dormant`)."""
        return list(self.decoder.output_layers)

    def output_heads(self) -> list[nn.Linear]:
        """The Linears that read the decoder MLP's last layer: distance, then waypoints."""
        return [self.dist_predictor[0], self.action_predictor[0]]

    def config_dict(self) -> dict[str, Any]:
        """The constructor arguments as a plain dict (stored beside weights in our checkpoints)."""
        return asdict(self.config)

    @classmethod
    def from_official(cls, path: str, strict: bool = True, **config: Any) -> "ViNT":
        """Build a ViNT (``config`` = constructor kwargs, released defaults) and load an official checkpoint.

        Nothing in the file is executed. Missing / unexpected keys fail when ``strict`` (listing them) and
        are reported as a warning otherwise; shape mismatches always fail with key and both shapes.
        """
        from vint_adapt.checkpoint import load_official_checkpoint, load_state_dict_checked

        model = cls(**config)
        missing, unexpected = load_state_dict_checked(model, load_official_checkpoint(path), str(path), strict)
        if missing or unexpected:
            import warnings

            warnings.warn(f"{path}: missing keys {missing}, unexpected keys {unexpected}", stacklevel=2)
        return model
