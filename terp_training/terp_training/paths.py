"""Where the package's shipped files (models/, launch/, test/fixtures/) live.

Through rospkg when ROS knows the `terp` package (a catkin workspace, or ROS_PACKAGE_PATH naming
this checkout), else relative to this source tree, so the same scripts run with and without ROS.
"""

from __future__ import annotations

import os
from pathlib import Path

SOURCE_ROOT = Path(__file__).resolve().parents[2]  # the repository (terp_training/terp_training/..)


def package_root() -> Path:
    """The `terp` package's folder: rospkg's answer when there is one, else this source tree."""
    if os.environ.get("ROS_PACKAGE_PATH"):
        try:
            import rospkg
        except ImportError:
            return SOURCE_ROOT
        try:
            return Path(rospkg.RosPack().get_path("terp"))
        except rospkg.ResourceNotFound:
            pass
    return SOURCE_ROOT


def models_dir() -> Path:
    """The shipped TorchScript models and their cards."""
    return package_root() / "models"


def configs_dir() -> Path:
    """The shipped training configs (TOML)."""
    return package_root() / "terp_training" / "configs"


def resolve_config(value: str | Path) -> Path:
    """A config path as given when it exists, else a shipped config by name (``attn_drl`` or
    ``attn_drl.toml`` -> configs_dir()/attn_drl.toml) when that exists, else `value` unchanged (the
    loader then says it is missing)."""
    path = Path(value)
    if path.exists():
        return path
    shipped = configs_dir() / (path.name if path.suffix == ".toml" else f"{path.name}.toml")
    return shipped if shipped.exists() else path
