"""The README's parameter table states the defaults compiled into the core."""

from __future__ import annotations

from pathlib import Path

import pytest

from terp_training import core

README = Path(__file__).resolve().parents[2] / "README.md"


def readme_parameter_rows() -> dict[str, str]:
    lines = README.read_text().splitlines()
    start = lines.index("| name | default | unit | range | meaning |")
    rows = {}
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = cells[1]
    return rows


def test_readme_lists_every_parameter_with_its_default():
    rows = readme_parameter_rows()
    defaults = core.default_params()
    assert set(rows) == set(defaults)
    for name, value in defaults.items():
        if isinstance(value, str):
            assert rows[name] == value, name
        else:
            assert float(rows[name]) == pytest.approx(value), name
