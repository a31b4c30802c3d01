"""A TERP run against each baseline's run on the hazard lines they share: arrivals per scenario,
pooled, and the exact McNemar p of the paired arrivals (terp_training.stats); and the CEG of
the hazard lines both arrive on.

    .venv/bin/python results/validation/probes/route_lookahead/pooled.py gt60_arc4_edge \
        baselines_dwa:dwa baselines_ego_graphs:ego_graph baselines_ego_graphs:ego_graph_plus

The TERP run's folder first, then FOLDER:METHOD for each baseline (folders relative to this
probe).
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

from terp_training.stats import mcnemar

HERE = Path(__file__).resolve().parent
SCENARIOS = ("low", "medium", "high", "curb")


def load(folder: str, method: str | None = None) -> dict[str, dict]:
    rows = [
        json.loads(line) for line in (HERE / folder / "episodes.jsonl").read_text().splitlines()
    ]
    return {r["key"].split("/", 1)[1]: r for r in rows if method in (None, r["method"])}


def main(argv: list[str]) -> None:
    terp = load(argv[0])
    for folder, method in (a.split(":") for a in argv[1:]):
        other = load(folder, method)
        keys = [k for k, r in other.items() if r["line"]["kind"] == "hazard"]
        t = sum(terp[k]["success"] for k in keys)
        o = sum(other[k]["success"] for k in keys)
        only_t = sum(terp[k]["success"] and not other[k]["success"] for k in keys)
        only_o = sum(other[k]["success"] and not terp[k]["success"] for k in keys)
        per = ", ".join(
            f"{s} {sum(terp[k]['success'] for k in keys if other[k]['scenario'] == s)}"
            f"/{sum(other[k]['success'] for k in keys if other[k]['scenario'] == s)}"
            for s in SCENARIOS
        )
        print(
            f"- {method}: {len(keys)} hazard lines, TERP {t} against {o} "
            f"({100 * (t - o) / len(keys):+.0f} points; per scenario TERP/{method}: {per}); "
            f"only TERP {only_t}, only {method} {only_o}, "
            f"exact McNemar p = {mcnemar(only_t, only_o):.2g}"
        )
        both = [k for k in keys if terp[k]["success"] and other[k]["success"]]
        if both:
            ceg = [(terp[k]["ceg_m"], other[k]["ceg_m"]) for k in both]
            print(
                f"  CEG [m] over the {len(both)} hazard lines both arrive on: TERP mean "
                f"{statistics.mean(a for a, _ in ceg):.3f} (median "
                f"{statistics.median(a for a, _ in ceg):.3f}), {method} "
                f"{statistics.mean(b for _, b in ceg):.3f} "
                f"({statistics.median(b for _, b in ceg):.3f})"
            )


if __name__ == "__main__":
    main(sys.argv[1:])
