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
