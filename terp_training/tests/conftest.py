"""Shared pytest fixtures: paths of the cross-language golden files and their tolerances; SB3's
logs kept in pytest's temporary folder."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from terp_training.gridio import load_grid

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "test" / "fixtures"


@pytest.fixture(scope="session", autouse=True)
def _sb3_logs_in_pytest_tmp(tmp_path_factory):
    """stable-baselines3 makes a log folder for every model it sets up a logger for, in the
    system's temporary folder unless SB3_LOGDIR names one: keep them where pytest cleans up."""
    before = os.environ.get("SB3_LOGDIR")
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3"))
    yield
    if before is None:
        os.environ.pop("SB3_LOGDIR", None)
    else:
        os.environ["SB3_LOGDIR"] = before


@pytest.fixture(scope="session")
def fixtures() -> Path:
    return FIXTURES


@pytest.fixture(scope="session")
def golden(fixtures: Path):
    """golden("terrain_elevation") -> the committed grid as float32."""

    def read(name: str) -> np.ndarray:
        return load_grid(fixtures / f"{name}.txt")

    return read


@pytest.fixture(scope="session")
def golden_atol():
    """golden_atol(stem) -> the tolerance the export wrote beside the golden pair of `stem`.pt
    (in `stem`.json, terp_training.export.tolerance): how far another CPU's output may lie
    from it."""

    def read(stem: Path) -> float:
        return float(json.loads(Path(f"{stem}.json").read_text())["golden_atol"])

    return read


@pytest.fixture(scope="session")
def terrain_atol(fixtures: Path) -> dict[str, float]:
    """The cost-map chain's tolerances against the terrain_*.txt grids, on any CPU."""
    return json.loads((fixtures / "terrain_tolerances.json").read_text())


@pytest.fixture(scope="session")
def cell_moved():
    """cell_moved(grid) -> a copy of `grid` (..., n, n) whose cell at its steepest horizontal
    step is swapped with the cell beside it: one input cell moved, for mutation checks of a
    golden tolerance."""

    def move(grid: np.ndarray) -> np.ndarray:
        g = grid.copy()
        plane = g.reshape(-1, *g.shape[-2:])[0]
        steps = np.abs(np.diff(plane, axis=1))
        r, c = np.unravel_index(np.argmax(steps), steps.shape)
        plane[r, c], plane[r, c + 1] = plane[r, c + 1], plane[r, c]
        return g

    return move
