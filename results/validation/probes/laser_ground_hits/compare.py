"""Runs of TERP on the same validation tasks, side by side: arrivals per scenario on hazard (H)
and clear (C) lines, the failures by kind, and each run paired against the first with the
exact McNemar p (terp_training.stats).

    .venv/bin/python results/validation/probes/laser_ground_hits/compare.py \
        NAME=FOLDER NAME=FOLDER:METHOD ...

FOLDER:METHOD takes that method's rows of a run of several methods. The first run is the
reference; every run must hold the same tasks (keys).
"""

from __future__ import annotations

import collections
import json
import sys
from pathlib import Path

from terp_training.stats import mcnemar

SCENARIOS = ("low", "medium", "high", "curb")


def load(folder: str) -> dict[str, dict]:
    folder, _, method = folder.partition(":")
    rows = [json.loads(line) for line in (Path(folder) / "episodes.jsonl").read_text().splitlines()]
    if method:
        rows = [r for r in rows if r["method"] == method]
        if not rows:
            raise SystemExit(f"{folder} holds no rows of method {method}")
    return {r["key"].split("/", 1)[1]: r for r in rows}  # the task, whichever method


def row(name: str, runs: dict[str, dict]) -> str:
    cells = []
    for kind in ("hazard", "clear"):
        for s in SCENARIOS:
            sub = [r for r in runs.values() if r["scenario"] == s and r["line"]["kind"] == kind]
            cells.append(f"{sum(r['success'] for r in sub)}/{len(sub)}")
    totals = [
        sum(r["success"] for r in runs.values() if r["line"]["kind"] == kind)
        for kind in ("hazard", "clear")
    ]
    failures = collections.Counter(r["outcome"] for r in runs.values() if not r["success"])
    return (
        f"| {name} | "
        + " | ".join(cells)
        + f" | {totals[0]} | {totals[1]} | "
        + ", ".join(f"{c} {n}" for c, n in failures.most_common())
        + " |"
    )


def main(argv: list[str]) -> None:
    runs = {}
    for arg in argv:
        name, _, folder = arg.partition("=")
        runs[name] = load(folder)
    names = list(runs)
    reference = runs[names[0]]
    for name in names[1:]:
        if set(runs[name]) != set(reference):
            raise SystemExit(f"{name} holds other tasks than {names[0]}")
    print("| run | " + " | ".join(f"{s} H" for s in SCENARIOS) + " | "
          + " | ".join(f"{s} C" for s in SCENARIOS) + " | hazard | clear | failures |")  # fmt: skip
    print("|" + "---|" * (len(SCENARIOS) * 2 + 4))
    for name in names:
        print(row(name, runs[name]))
    print()
    for name in names[1:]:
        only = sum(runs[name][k]["success"] and not reference[k]["success"] for k in reference)
        lost = sum(reference[k]["success"] and not runs[name][k]["success"] for k in reference)
        print(f"- {name} against {names[0]}: arrived only in {name} {only}, only in {names[0]} "
              f"{lost} (exact McNemar p = {mcnemar(only, lost):.3g})")  # fmt: skip


if __name__ == "__main__":
    main(sys.argv[1:])
