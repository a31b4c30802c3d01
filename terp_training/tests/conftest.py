"""Shared pytest fixtures: paths of the cross-language golden files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from terp_training.gridio import load_grid

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "test" / "fixtures"


@pytest.fixture(scope="session")
def fixtures() -> Path:
    return FIXTURES


@pytest.fixture(scope="session")
def golden(fixtures: Path):
    """golden("terrain_elevation") -> the committed grid as float32."""

    def read(name: str) -> np.ndarray:
        return load_grid(fixtures / f"{name}.txt")

    return read
