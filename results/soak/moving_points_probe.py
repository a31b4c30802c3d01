"""Where the planner's most laborious cycles come from, in process: the soak's kind of episode
(medium terrain, LiDAR maps, two moving obstacles, TERP with the laser ring; bridge seeds
FIRST .. LAST - 1). For the 8 most laborious cycles it prints the work, the prediction's (pose,
point) pairs, how many of the newest frame's points the tracker gives a velocity
(core.estimate_motion over the frames the velocity stage uses), the newest frame's points, the
nearest moving obstacle [m] and the time into the episode [s].

    .venv/bin/python results/soak/moving_points_probe.py 6 16
"""

from __future__ import annotations

import sys

import numpy as np
from work_probe import cycles

from terp_training import core


def main(first: int, last: int) -> None:
    rows = []
    for seed, method, sim, step in cycles(range(first, last)):
        frames = list(method.frames)
        oldest = min(9, len(frames) - 1)
        moving = 0
        if oldest > 0:
            velocity = core.estimate_motion(frames[0], frames[oldest], 0.1 * oldest)
            moving = int((np.abs(velocity).sum(axis=1) > 0).sum())
        here = np.array([step.state.x, step.state.y])
        gaps = [float(np.linalg.norm(p - here)) for p in sim.obstacle_positions()]
        rows.append(
            (
                method.last["work"],
                method.last["pose_point_pairs"],
                moving,
                len(frames[0]),
                min(gaps, default=-1.0),
                seed,
                step.state.t,
            )
        )
    r = np.array(rows)
    median = float(np.median(r[:, 0]))
    print(
        f"cycles {len(r)}, work median {median:.0f}, max {r[:, 0].max():.0f}, "
        f"over 5 x the median {int((r[:, 0] > 5 * median).sum())}"
    )
    for i in np.argsort(r[:, 0])[-8:]:
        w, p, m, n, gap, seed, t = r[i]
        print(
            f"work {w:.0f}, pairs {p:.0f}, moving points {m:.0f} of {n:.0f}, nearest moving "
            f"obstacle {gap:.2f} m, seed {seed:.0f}, {t:.1f} s into the episode"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]), int(sys.argv[2]))
