"""Plain-text grids shared by the Python and C++ tests (golden files).

Format: lines starting with ``#`` are comments; every other line is one row of whitespace-separated
numbers. ``numpy.loadtxt`` reads it directly, and so does the C++ tests' ``readGrid``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def save_grid(path: str | Path, values: np.ndarray, comment: str) -> None:
    """Writes a 1-D or 2-D array with 9 significant digits (float32 round-trips exactly)."""
    array = np.atleast_2d(np.asarray(values, dtype=np.float64))
    if array.ndim != 2:
        raise ValueError(f"save_grid: expected a 1-D or 2-D array, got shape {values.shape}")
    np.savetxt(path, array, fmt="%.9g", header=comment)


def load_grid(path: str | Path) -> np.ndarray:
    """Reads a grid written by save_grid() as float32 (1-D files come back 1-D)."""
    return np.loadtxt(path, dtype=np.float32, comments="#")
