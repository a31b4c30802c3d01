"""The README's parameter table states the defaults compiled into the core."""

from __future__ import annotations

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
