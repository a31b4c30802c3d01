"""The planner's work per cycle in process, on the soak's kind of episode: medium terrain, LiDAR
maps, two moving obstacles, TERP with the laser ring (bridge seeds 0 .. N-1, default_rng(seed)).
Prints the cycles' median, 99th percentile and largest work, the largest over the median, the
cycles over 5 x the median, and the largest cycles' (pose, point) pairs.

    .venv/bin/python results/soak/work_probe.py 6
"""

from __future__ import annotations

import sys

import numpy as np

from terp_training.eval.methods import Terp
from terp_training.sim.navigation import NavigationSim, ObstacleParams, SimConfig


def cycles(seeds):
    """Each control cycle of the soak's kind of episode, as (seed, method, sim, step) after
    method.act() and before the command drives the step (moving_points_probe.py uses it too)."""
    for seed in seeds:
        method = Terp(laser=True)
        config = SimConfig(
            families=("medium",),
            perception="lidar",
            obstacles=ObstacleParams(count=2),
            costmap=method.costmap(),
        )
        sim = NavigationSim(config)
        try:
            step = sim.reset(np.random.default_rng(seed), family="medium")
            method.start(sim)
            while not sim.done:
                command = method.act(sim, step)
                yield seed, method, sim, step
                step = sim.step(*command)
        finally:
            sim.close()


def main(episodes: int) -> None:
    work, pairs = [], []
    for _, method, _, _ in cycles(range(episodes)):
        work.append(method.last["work"])
        pairs.append(method.last["pose_point_pairs"])
    w, p = np.array(work), np.array(pairs)
    median = float(np.median(w))
    top = np.argsort(w)[-3:]
    print(
        f"cycles {len(w)}, work median {median:.0f}, p99 {np.percentile(w, 99):.0f}, "
        f"max {w.max()} ({w.max() / median:.2f} x the median), over 5 x the median "
        f"{int((w > 5 * median).sum())}; the largest cycles' pairs {[int(p[i]) for i in top]}"
    )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 6)
