"""The fast world's outcomes and tilts against pybullet's, for a change to the kinematic Husky.

pybullet's episodes (the agreement trajectories' go-to-goal law, bench.fast_world) are driven once
and cached; the kinematic world then replays their commands and drives the same law in closed
loop, with whichever build of the core is on the path (PYTHONPATH=<worktree>/terp_training for a
patched one). `training`: trajectories on training-block seeds (TRAIN_BASE), where a change is
screened; `validation`: the agreement trajectories themselves (bench.fast_world agreement).

    python screen.py cache training 200            # pybullet, ~4 min on 2 cores
    python screen.py kin training 200 OUT.json     # the kinematic world, ~30 s
"""

from __future__ import annotations

import json
import os
import pickle
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import terp_training.core as core
from terp_training.bench.fast_world import OUTCOME_CLASS, SCENARIOS, Law, _run, trajectory_seed
from terp_training.eval.tasks import benchmark_episode
from terp_training.protocol import block_of
from terp_training.sim.navigation import NavigationSim, SimConfig

TRAIN_BASE = 9_000  # training-block terrain seeds of the screen


def seed_of(block: str, index: int) -> tuple[str, int, int]:
    """(scenario, terrain seed, episode index) of trajectory `index` of `block`."""
    if block == "validation":
        return trajectory_seed(index)
    family, i = SCENARIOS[index % len(SCENARIOS)], index // len(SCENARIOS)
    seed = TRAIN_BASE + 1000 * SCENARIOS.index(family) + i
    assert block_of(seed) == "training"
    return family, seed, i


def drive(physics: str, block: str, index: int, commands=None):
    family, seed, i = seed_of(block, index)
    sim = NavigationSim(SimConfig(physics=physics), perceive=False)
    try:
        return _run(sim, benchmark_episode(family, seed, i), Law.draw(seed), commands)
    finally:
        sim.close()


def bullet(args):
    block, index = args
    states, commands, outcome = drive("pybullet", block, index)
    return index, commands, OUTCOME_CLASS[outcome], [(s.roll, s.pitch) for s in states]


def kinematic(args):
    block, index, commands, tilts = args
    replay, _, replayed = drive("kinematic", block, index, commands)
    _, _, looped = drive("kinematic", block, index)
    n = min(len(replay), len(tilts))
    roll = [abs(tilts[t][0] - replay[t].roll) for t in range(1, n)]
    pitch = [abs(tilts[t][1] - replay[t].pitch) for t in range(1, n)]
    return (
        index,
        OUTCOME_CLASS[replayed] if replayed else "replay ended",
        OUTCOME_CLASS[looped],
        roll,
        pitch,
    )


def main(mode: str, block: str, count: int, out: str | None) -> None:
    cache = Path(os.environ.get("TMPDIR", "/tmp")) / f"stance_probe_bullet_{block}_{count}.pkl"
    if mode == "cache":
        with ProcessPoolExecutor(2) as pool:
            rows = list(pool.map(bullet, [(block, i) for i in range(count)]))
        cache.write_bytes(pickle.dumps(rows))
        return
    rows = pickle.loads(cache.read_bytes())
    with ProcessPoolExecutor(2) as pool:
        res = list(pool.map(kinematic, [(block, i, c, t) for i, c, _, t in rows]))
    truth = {i: outcome for i, _, outcome, _ in rows}
    roll = np.degrees(np.concatenate([r[3] for r in res]))
    pitch = np.degrees(np.concatenate([r[4] for r in res]))
    summary = {
        "core": core.__file__,
        "n": count,
        "same_replay": sum(truth[r[0]] == r[1] for r in res),
        "same_loop": sum(truth[r[0]] == r[2] for r in res),
        "roll_med": float(np.median(roll)),
        "roll_p90": float(np.percentile(roll, 90)),
        "pitch_med": float(np.median(pitch)),
        "pitch_p90": float(np.percentile(pitch, 90)),
        "loop_diff": {r[0]: (truth[r[0]], r[2]) for r in res if truth[r[0]] != r[2]},
    }
    if out:
        Path(out).write_text(json.dumps(summary, indent=1))
    print(json.dumps(summary))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4] if len(sys.argv) > 4 else None)
