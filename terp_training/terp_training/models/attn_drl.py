"""The Attn-DRL network of paper Fig. 4 as a stable-baselines3 features extractor.

Two branches over the ``TerpAttnDRL-v0`` observation:

- map branch: E_N (1 x n x n) -> conv 3 x 3 to 8 channels -> CBAM (channel, then spatial
  attention) = F_ref (8 x n x n, whose channel sum is the attention mask, Eq. 7) -> the
  dimension-reduction conv -> flatten -> LayerNorm;
- vector branch: the 25 values (d_goal, alpha_goal, alpha_relative, |roll|, |pitch|, h) -> FC
  layers with LayerNorm.

The concatenation is the state feature; SB3's actor puts the merged FC layers and the tanh on
top of it, its critic puts its FC layers on (feature, action). Each of actor and critic owns one
extractor (SB3's default for DDPG); the actor's map branch is the exported attention branch.

Sizes scaled down from the authors' (docs/sources.md) so DDPG trains on two CPU cores, each change
with its reason (the model card repeats them):

- reduction conv 8 -> 4 channels, 5 x 5, **stride 2** (authors: stride 1): the flattened map
  feature shrinks from 4 x 36 x 36 = 5184 to 4 x 18 x 18 = 1296 values, and with it the first
  merged FC layer by 4x;
- vector branch FC 128 -> 128 (authors: 300 -> 1224); merged FC layers set by the training
  config (default 256 -> 64 -> 2, authors: 3000 -> 500 -> 30 -> 2);
- no dropout (authors: 0.25): it adds noise to DDPG's bootstrapped targets, and short runs
  cannot average it out.
"""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from terp_training.models.attention import AttentionMask, MapAttentionBranch


class AttnDrlFeatures(BaseFeaturesExtractor):
    """Dict(elevation (1, n, n), vector (m,)) -> concat(map feature, vector feature)."""

    def __init__(
        self,
        observation_space: gym.spaces.Dict,
        channels: int = 8,
        reduced_channels: int = 4,
        reduction_kernel: int = 5,
        reduction_stride: int = 2,
        spatial_kernel: int = 3,
        vector_hidden: tuple[int, ...] = (128, 128),
    ) -> None:
        elevation = observation_space["elevation"]
        vector = observation_space["vector"]
        if len(elevation.shape) != 3 or elevation.shape[0] != 1:
            raise ValueError(f"elevation must be (1, n, n), got {elevation.shape}")
        n = elevation.shape[-1]
        side = (n - reduction_kernel) // reduction_stride + 1
        if side < 1:
            raise ValueError(f"a {n} x {n} map is smaller than the {reduction_kernel} kernel")
        map_dim = reduced_channels * side * side
        vector_dim = vector_hidden[-1] if vector_hidden else vector.shape[0]
        super().__init__(observation_space, features_dim=map_dim + vector_dim)
        self.attention = MapAttentionBranch(channels, reduction=4, spatial_kernel=spatial_kernel)
        self.reduce = nn.Sequential(
            nn.Conv2d(channels, reduced_channels, reduction_kernel, stride=reduction_stride),
            nn.ReLU(),
            nn.Flatten(),
            nn.LayerNorm(map_dim),
        )
        layers: list[nn.Module] = []
        width = vector.shape[0]
        for h in vector_hidden:
            layers += [nn.Linear(width, h), nn.LayerNorm(h), nn.ReLU()]
            width = h
        self.vector = nn.Sequential(*layers)

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        f_ref = self.attention(observations["elevation"])
        return torch.cat([self.reduce(f_ref), self.vector(observations["vector"])], dim=1)

    def attention_mask(self) -> AttentionMask:
        """The E_N -> A module (Eq. 7) sharing this extractor's map-branch weights."""
        return AttentionMask(self.attention)
