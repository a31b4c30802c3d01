"""Export of trained networks to TorchScript files that the C++ cores load."""

from terp_training.export.torchscript import (
    export_attention_mask,
    export_policy,
    load_torchscript,
)

__all__ = ["export_attention_mask", "export_policy", "load_torchscript"]
