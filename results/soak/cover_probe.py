"""The planner's work per cycle in process with another obstacle_cover_radius, on the soak's kind
of episode (work_probe.cycles; bridge seeds FIRST .. LAST - 1), and the crossing episodes with it
(``crossing``: runs terp_training.eval.crossing's command line with TERP's radius replaced).

    .venv/bin/python results/soak/cover_probe.py work 0 6 0.3
    .venv/bin/python results/soak/cover_probe.py crossing 0.3 --held-out 30000 --obstacles 1 \
        --seeds 0-29 --all --laser on
"""

from __future__ import annotations

import sys

import numpy as np
import work_probe

from terp_training.eval import crossing, methods


def with_radius(radius: float) -> type[methods.Terp]:
    class Covered(methods.Terp):
        def __init__(self, **kw):
            super().__init__(params={"obstacle_cover_radius": radius}, **kw)

    return Covered


def work(first: int, last: int, radius: float) -> None:
    work_probe.Terp = with_radius(radius)
    w, pairs = [], []
    for _, m, _, _ in work_probe.cycles(range(first, last)):
        w.append(m.last["work"])
        pairs.append(m.last["pose_point_pairs"])
    w, p = np.array(w), np.array(pairs)
    median = float(np.median(w))
    print(
        f"cover {radius}: cycles {len(w)}, work median {median:.0f}, p99 "
        f"{np.percentile(w, 99):.0f}, max / median {w.max() / median:.2f}, over 5 x "
        f"{int((w > 5 * median).sum())}; pairs median {np.median(p):.0f}, max {p.max()}"
    )


if __name__ == "__main__":
    if sys.argv[1] == "work":
        work(int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]))
    else:
        crossing.Terp = with_radius(float(sys.argv[2]))
        crossing.main(sys.argv[3:])
