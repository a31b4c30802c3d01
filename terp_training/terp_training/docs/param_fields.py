"""The cores' parameter declarations as JSON (``config/param_fields.json``).

The dynamic_reconfigure ``.cfg`` scripts (``cfg/``) run at build time with the system Python,
where the bindings are not importable, so they read this file; so does the generated parameter
reference (``terp_training.docs.param_docs``, ``docs/parameters.md``). It is written from the
compiled cores, never by hand: ``python -m terp_training.docs.param_fields`` rewrites it, and a
pytest fails when it differs from what the cores declare.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from terp_training import core
from terp_training.paths import SOURCE_ROOT

PATH = SOURCE_ROOT / "config" / "param_fields.json"


def _portable(field: dict[str, Any]) -> dict[str, Any]:
    """One field with unbounded limits as null (JSON has no infinity)."""
    return {k: (None if isinstance(v, float) and math.isinf(v) else v) for k, v in field.items()}


def param_fields() -> dict[str, list[dict[str, Any]]]:
    """The fields of every C++ parameter struct, in declaration order: "costmap"
    (TerrainCostmapParams), "planner" (PlannerParams), and the ROS sides' "costmap_ros"
    (CostmapRosParams), "planner_ros" (PlannerRosParams) and "global_planner_ros"
    (GlobalPlannerRosParams)."""
    ros = core.ros_param_fields()
    return {
        "costmap": [_portable(f) for f in core.param_fields()],
        "planner": [_portable(f) for f in core.planner_param_fields()],
        "costmap_ros": [_portable(f) for f in ros["costmap"]],
        "planner_ros": [_portable(f) for f in ros["planner"]],
        "global_planner_ros": [_portable(f) for f in ros["global_planner"]],
    }


def render() -> str:
    return json.dumps(param_fields(), indent=1) + "\n"


def main(path: Path = PATH) -> None:
    path.write_text(render(), encoding="utf-8")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
