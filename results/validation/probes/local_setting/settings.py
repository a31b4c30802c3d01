"""Each method in the benchmark's two settings on the same tasks: arrivals per scenario and line
kind in `local` (the goal only, the paper's) and `route` (a route over the ground seen, in the
method's own cost), pooled over the hazard lines with the exact McNemar p of the paired
arrivals (terp_training.stats), timeouts and the median normalised length of hazard arrivals.

    .venv/bin/python results/validation/probes/local_setting/settings.py \
        terp_no_attention=gt60:../route_lookahead/gt60_arc4_edge \
        dwa=gt60_baselines:../step_slope/gt60_dwa ...

Each argument is METHOD=LOCAL_FOLDER:ROUTE_FOLDER, folders relative to this probe.
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

from terp_training.stats import mcnemar

HERE = Path(__file__).resolve().parent
SCENARIOS = ("low", "medium", "high", "curb")


def load(folder: str, method: str) -> dict[str, dict]:
    lines = (HERE / folder / "episodes.jsonl").read_text().splitlines()
    rows = [json.loads(line) for line in lines]
    return {r["key"]: r for r in rows if r["method"] == method}


def arrivals(rows: dict[str, dict], keys: list[str], scenario: str, kind: str) -> str:
    sub = [k for k in keys if rows[k]["scenario"] == scenario and rows[k]["line"]["kind"] == kind]
    return f"{sum(rows[k]['success'] for k in sub)}/{len(sub)}"


def main(argv: list[str]) -> None:
    if not argv:
        raise SystemExit(__doc__)
    print("| method | setting | " + " | ".join(f"{s} hazard | {s} clear" for s in SCENARIOS)
          + " | hazard pooled | hazard timeouts | median length (hazard arrivals) |")  # fmt: skip
    print("|---|---|" + "---|" * (2 * len(SCENARIOS) + 3))
    tests = []
    for arg in argv:
        method, folders = arg.split("=")
        local_folder, route_folder = folders.split(":")
        local, route = load(local_folder, method), load(route_folder, method)
        keys = sorted(set(local) & set(route))
        if not keys:
            raise SystemExit(f"{method}: no task in both {local_folder} and {route_folder}")
        hazard = [k for k in keys if local[k]["line"]["kind"] == "hazard"]
        for name, rows in (("local", local), ("route", route)):
            cells = " | ".join(
                f"{arrivals(rows, keys, s, 'hazard')} | {arrivals(rows, keys, s, 'clear')}"
                for s in SCENARIOS
            )
            arrived = [rows[k] for k in hazard if rows[k]["success"]]
            length = statistics.median(r["normalized_length"] for r in arrived) if arrived else 0
            timeouts = sum(rows[k]["outcome"] == "timeout" for k in hazard)
            print(f"| {method} | {name} | {cells} | {len(arrived)}/{len(hazard)} | {timeouts} "
                  f"| {length:.2f} |")  # fmt: skip
        only_route = sum(route[k]["success"] and not local[k]["success"] for k in hazard)
        only_local = sum(local[k]["success"] and not route[k]["success"] for k in hazard)
        tests.append(
            f"- {method}: over {len(hazard)} hazard lines only the route arrives in {only_route}, "
            f"only local in {only_local}, exact McNemar p = {mcnemar(only_route, only_local):.2g}"
        )
    print("\n" + "\n".join(tests))


if __name__ == "__main__":
    main(sys.argv[1:])
