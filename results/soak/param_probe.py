"""The planner's work per cycle in process with other planner parameters, on the soak's kind of
episode (work_probe.cycles; bridge seeds FIRST .. LAST - 1), and the crossing episodes with them
(``crossing``: runs terp_training.eval.crossing's command line with TERP's parameters replaced).
Parameters are NAME=VALUE pairs of the planner's (core.planner_param_fields()).

    .venv/bin/python results/soak/param_probe.py work 0 6 obstacle_cover_radius=0.3
    .venv/bin/python results/soak/param_probe.py crossing obstacle_cover_radius=0.3 -- \
        --held-out 30000 --obstacles 1 --seeds 0-29 --all --laser on
"""

from __future__ import annotations

import sys

import numpy as np
import work_probe

from terp_training import core
from terp_training.eval import crossing, methods


def parse(pairs: list[str]) -> dict[str, float | int]:
    """NAME=VALUE pairs as planner parameters, each of its field's type (int where the default
    is)."""
    defaults = {f["name"]: f["default"] for f in core.planner_param_fields()}
    out: dict[str, float | int] = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or name not in defaults:
            raise SystemExit(f"not a planner parameter NAME=VALUE: {pair!r}")
        out[name] = int(value) if isinstance(defaults[name], int) else float(value)
    return out


def with_params(params: dict[str, float | int]) -> type[methods.Terp]:
    class Probed(methods.Terp):
        def __init__(self, **kw):
            super().__init__(params=params, **kw)

    return Probed


def work(first: int, last: int, params: dict[str, float | int]) -> None:
    work_probe.Terp = with_params(params)
    w, pairs = [], []
    for _, m, _, _ in work_probe.cycles(range(first, last)):
        w.append(m.last["work"])
        pairs.append(m.last["pose_point_pairs"])
    w, p = np.array(w), np.array(pairs)
    median = float(np.median(w))
    print(
        f"{params or 'defaults'}: cycles {len(w)}, work median {median:.0f}, p99 "
        f"{np.percentile(w, 99):.0f}, max {w.max()} ({w.max() / median:.2f} x the median), "
        f"over 5 x {int((w > 5 * median).sum())}, over 4 x {int((w > 4 * median).sum())}; "
        f"pairs median {np.median(p):.0f}, max {p.max()}"
    )


if __name__ == "__main__":
    if sys.argv[1] == "work":
        work(int(sys.argv[2]), int(sys.argv[3]), parse(sys.argv[4:]))
    else:
        args = sys.argv[2:]
        split = args.index("--") if "--" in args else len(args)
        crossing.Terp = with_params(parse(args[:split]))
        crossing.main(args[split + 1 :])
