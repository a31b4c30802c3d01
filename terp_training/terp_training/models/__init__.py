"""Networks of TERP (PyTorch)."""

from terp_training.models.attention import (
    CBAM,
    AttentionMask,
    ChannelAttention,
    MapAttentionBranch,
    SpatialAttention,
)
from terp_training.models.dwa_rl import DwaRlPolicyNet

__all__ = [
    "CBAM",
    "AttentionMask",
    "ChannelAttention",
    "DwaRlPolicyNet",
    "MapAttentionBranch",
    "SpatialAttention",
]
