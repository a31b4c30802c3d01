"""Networks of TERP (PyTorch)."""

from terp_training.models.attention import (
    CBAM,
    AttentionMask,
    ChannelAttention,
    MapAttentionBranch,
    SpatialAttention,
)

__all__ = ["CBAM", "AttentionMask", "ChannelAttention", "MapAttentionBranch", "SpatialAttention"]
