"""How many 0.5 m cells `core.step_cells` marks on the first 10 validation terrains of each
scenario, with and without hazards (the bare ground is TerrainParams(hazards=False)).

Cells are world-aligned, each the highest of its 0.2 m terrain samples (as the ground-truth
frames and the OctoMap keep the highest point). Run from the repository root:
``.venv/bin/python results/validation/probes/step_cells/probe.py``.
"""

from __future__ import annotations

import numpy as np

from terp_training import core
from terp_training.protocol import eval_episodes
from terp_training.sim.terrain import Terrain, TerrainParams

CELL = 0.5  # [m]


def max_cells(terrain: Terrain) -> np.ndarray:
    k = round(CELL / terrain.resolution)
    n = (terrain.heights.shape[0] - 1) // k
    blocks = terrain.heights[: n * k, : n * k].reshape(n, k, n, k)
    return blocks.max(axis=(1, 3)).astype(np.float32)


def main() -> None:
    print("scenario max_step[m] bare[% of cells] hazards[% of cells]")
    for family in ("low", "medium", "high", "curb"):
        episodes = eval_episodes("validation", [family], 10)
        for max_step in (0.13, 0.2):
            share = {False: [], True: []}
            for e in episodes:
                for hazards in (False, True):
                    terrain = Terrain.generate(family, e.seed, TerrainParams(hazards=hazards))
                    cells = max_cells(terrain)
                    steps = core.step_cells(cells, np.ones_like(cells, bool), max_step)
                    share[hazards].append(100 * steps.mean())
            print(f"{family} {max_step} {np.mean(share[False]):.2f} {np.mean(share[True]):.2f}")


if __name__ == "__main__":
    main()
