"""The attention part of the Attn-DRL map branch (paper Sec. III-B, IV-B, Fig. 4).

The map branch starts with a 3 x 3 convolution from the normalised elevation map E_N to 8
channels, followed by CBAM (Woo et al., ECCV 2018): channel attention, then spatial attention.
Its output is the refined feature F_ref (8 x n x n), and the attention mask is the unweighted
channel sum A = sum_k F_ref[k] (paper Eq. 7). Everything here is fully convolutional, so one
network serves any grid size n.
"""

from __future__ import annotations

import torch
from torch import nn


class ChannelAttention(nn.Module):
    """CBAM channel attention: a shared MLP over average- and max-pooled channel descriptors."""

    def __init__(self, channels: int, reduction: int = 4) -> None:
        super().__init__()
        hidden = max(1, channels // reduction)
        self.mlp = nn.Sequential(
            nn.Linear(channels, hidden), nn.ReLU(inplace=True), nn.Linear(hidden, channels)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        avg = self.mlp(x.mean(dim=(2, 3)))
        peak = self.mlp(x.amax(dim=(2, 3)))
        weights = torch.sigmoid(avg + peak)
        return x * weights[:, :, None, None]


class SpatialAttention(nn.Module):
    """CBAM spatial attention: a k x k convolution over the channel-mean and channel-max maps."""

    def __init__(self, kernel_size: int = 3) -> None:
        super().__init__()
        if kernel_size % 2 != 1:
            raise ValueError(f"kernel_size must be odd, got {kernel_size}")
        self.conv = nn.Conv2d(2, 1, kernel_size, padding=kernel_size // 2)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        descriptor = torch.cat([x.mean(dim=1, keepdim=True), x.amax(dim=1, keepdim=True)], dim=1)
        return x * torch.sigmoid(self.conv(descriptor))


class CBAM(nn.Module):
    """Channel attention followed by spatial attention."""

    def __init__(self, channels: int, reduction: int = 4, spatial_kernel: int = 3) -> None:
        super().__init__()
        self.channel = ChannelAttention(channels, reduction)
        self.spatial = SpatialAttention(spatial_kernel)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.spatial(self.channel(x))


class MapAttentionBranch(nn.Module):
    """E_N (B x 1 x n x n, metres) -> F_ref (B x channels x n x n), non-negative.

    The spatial kernel defaults to the authors' 3 x 3 (the CBAM paper uses 7 x 7, which costs
    more to train on a CPU).
    """

    def __init__(self, channels: int = 8, reduction: int = 4, spatial_kernel: int = 3) -> None:
        super().__init__()
        self.conv = nn.Conv2d(1, channels, kernel_size=3, padding=1)
        self.cbam = CBAM(channels, reduction, spatial_kernel)

    def forward(self, normalized_elevation: torch.Tensor) -> torch.Tensor:
        return self.cbam(torch.relu(self.conv(normalized_elevation)))


class AttentionMask(nn.Module):
    """The exported contract: E_N (1 x 1 x n x n, float32) -> A (1 x n x n), Eq. 7."""

    def __init__(self, branch: MapAttentionBranch) -> None:
        super().__init__()
        self.branch = branch

    def forward(self, normalized_elevation: torch.Tensor) -> torch.Tensor:
        return self.branch(normalized_elevation).sum(dim=1)
