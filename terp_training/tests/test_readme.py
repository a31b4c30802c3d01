"""The README's parameter table states the defaults compiled into the core."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

from terp_training import core

README = Path(__file__).resolve().parents[2] / "README.md"


HEADER = "| name | default | unit | range | meaning |"


def readme_parameter_tables() -> list[dict[str, str]]:
    """Every parameter table of the README, in order, as {name: default}."""
    lines = README.read_text().splitlines()
    tables = []
    for start in [i for i, line in enumerate(lines) if line == HEADER]:
        rows = {}
        for line in lines[start + 2 :]:
            if not line.startswith("|"):
                break
            cells = [c.strip() for c in line.strip("|").split("|")]
            rows[cells[0]] = cells[1]
        tables.append(rows)
    return tables


@pytest.mark.parametrize(
    ("table", "defaults"),
    [(0, core.default_params), (1, core.default_planner_params)],
    ids=["cost-map", "planner"],
)
def test_readme_lists_every_parameter_with_its_default(table, defaults):
    rows = readme_parameter_tables()[table]
    defaults = defaults()
    assert set(rows) == set(defaults)
    for name, value in defaults.items():
        if isinstance(value, str):
            assert rows[name] == value, name
        else:
            assert float(rows[name]) == pytest.approx(value), name


SIM_PARAMS = [
    "terp_training.sim.terrain:TerrainParams",
    "terp_training.sim.world:HuskyParams",
    "terp_training.sim.lidar:LidarParams",
    "terp_training.sim.task:TaskParams",
    "terp_training.sim.navigation:ObstacleParams",
    "terp_training.envs.attn_drl:AttnDrlRewardParams",
    "terp_training.envs.dwa_rl:DwaRlRewardParams",
    "terp_training.envs.dwa_rl:DwaRlTeacherParams",
]


@pytest.mark.parametrize(("index", "target"), list(enumerate(SIM_PARAMS, start=2)), ids=SIM_PARAMS)
def test_readme_lists_every_simulation_parameter_with_its_default(index, target):
    module, name = target.split(":")
    cls = getattr(importlib.import_module(module), name)
    rows = readme_parameter_tables()[index]
    fields = cls.fields_table()
    assert list(rows) == [f["name"] for f in fields]
    for f in fields:
        assert float(rows[f["name"]]) == pytest.approx(f["default"]), f["name"]


def _cell(value) -> str:
    """A default as the README's tables write it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value == "":
        return '""'
    return str(value)


@pytest.mark.parametrize(
    ("index", "component"), [(10, "costmap"), (11, "planner")], ids=["costmap-ros", "planner-ros"]
)
def test_readme_lists_every_ros_side_parameter_with_its_default(index, component):
    rows = readme_parameter_tables()[index]
    fields = core.ros_param_fields()[component]
    assert list(rows) == [f["name"] for f in fields]
    for f in fields:
        d = f["default"]
        if isinstance(d, bool | str):
            assert rows[f["name"]] == _cell(d), f["name"]
        else:
            assert float(rows[f["name"]]) == pytest.approx(d), f["name"]


def test_readme_lists_every_bridge_parameter_with_its_default():
    from terp_training.sim_bridge import BridgeParams

    rows = readme_parameter_tables()[12]
    fields = BridgeParams.fields_table()
    assert list(rows) == [f["name"] for f in fields]
    for f in fields:
        d = f["default"]
        if isinstance(d, str):
            assert rows[f["name"]].startswith(d), f["name"]
        else:
            assert float(rows[f["name"]]) == pytest.approx(d), f["name"]
