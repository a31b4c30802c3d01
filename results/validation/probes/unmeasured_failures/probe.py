"""Where TERP tips over or touches the ground with its chassis on LiDAR maps: had its map ever
measured the ground it failed on? Re-runs the failed episodes of a terp-eval run (in process,
the run's own settings) and, at the failure, reads the last frames before it:

    .venv/bin/python results/validation/probes/unmeasured_failures/probe.py RUN_FOLDER

For each tip-over or chassis contact: the share of the cells under the robot's footprint (1.0 x
0.6 m, at the failing pose) that the frame 1 s and 2 s before had measured, the highest and
lowest E there against the true terrain's, and the true step under the footprint.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from terp_training.eval import runner
from terp_training.eval.methods import make_method

FAILURES = ("unstable", "collision")
LOOKBACK_S = (1.0, 2.0)


def footprint_cells(mapping, n: int, x: float, y: float, yaw: float) -> list[tuple[int, int]]:
    """The frame's cells whose centres lie within the chassis box at (x, y, yaw)."""
    centres = np.asarray(mapping.centres(n, n))
    dx, dy = centres[..., 0] - x, centres[..., 1] - y
    along = dx * math.cos(yaw) + dy * math.sin(yaw)
    across = -dx * math.sin(yaw) + dy * math.cos(yaw)
    inside = (np.abs(along) <= 0.5 + 0.25) & (np.abs(across) <= 0.3 + 0.25)  # half a cell more
    return list(zip(*np.nonzero(inside), strict=True))


def probe(run: Path, row: dict) -> dict:
    recorded = json.loads((run / "settings.json").read_text())
    kept = ("perception", "time_limit", "split", "laser", "setting")
    s = runner.Settings(**{k: v for k, v in recorded.items() if k in kept})
    key = row["method"]
    method = make_method(key, **s.method_kwargs(key))
    sim = runner.NavigationSim(runner.sim_config(s, row["scenario"], method))
    episode = runner.job_episode(runner.Job(key, row["scenario"], row["seed"], row["index"]), s)
    step = sim.reset(episode.rng, terrain=episode.terrain, task=episode.task.task)
    method.start(sim)
    frames = []  # (t, frame, mapping)
    while not sim.done:
        v, w = method.act(sim, step)
        frames.append((step.state.t, step.frame, sim.perception.mapping(step.state)))
        step = sim.step(v, w)
    st, terrain = step.state, sim.terrain
    n = int(np.asarray(frames[-1][1].observed).shape[0])
    out = {"task": f"{row['scenario']} {row['index']} ({row['line']['kind']})",
           "outcome": sim.outcome.value, "cause": sim.cause}  # fmt: skip
    for back in LOOKBACK_S:
        _, frame, mapping = min(frames, key=lambda f: abs(f[0] - (st.t - back)))
        cells = footprint_cells(mapping, n, st.x, st.y, st.yaw)
        observed = np.asarray(frame.observed)
        e = np.asarray(frame.elevation)
        centres = np.asarray(mapping.centres(n, n))
        true = [float(terrain.height_at(*centres[r, c])) - st.z for r, c in cells]
        out[f"measured_{back:g}s"] = float(np.mean([observed[r, c] for r, c in cells]))
        out[f"E_range_{back:g}s"] = [float(min(e[r, c] for r, c in cells)),
                                     float(max(e[r, c] for r, c in cells))]  # fmt: skip
        out[f"true_range_{back:g}s"] = [min(true), max(true)]
    sim.close()
    return out


def main() -> None:
    run = Path(sys.argv[1])
    rows = [json.loads(line) for line in (run / "episodes.jsonl").read_text().splitlines()]
    for row in rows:
        if row["outcome"] in FAILURES:
            print(json.dumps(probe(run, row)), flush=True)


if __name__ == "__main__":
    main()
