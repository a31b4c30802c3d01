"""LiDAR maps against ground-truth maps on the same validation tasks: per method and scenario,
arrivals on the hazard and the clear-line tasks, and the tasks only one of the two arrived in.

Run from the repository root: ``.venv/bin/python results/validation/probes/lidar/compare.py
[FOLDER]`` (prints the Markdown table of README.md). The LiDAR run is this folder, or FOLDER
(``terp-eval --split validation --episodes 30 --perception lidar``); the ground-truth run is
results/validation (the same tasks: the same seeds, the same rule for which line is a hazard).
"""

from __future__ import annotations

import collections
import json
import sys
from pathlib import Path

HERE = Path(__file__).parent
GROUND_TRUTH = HERE / "../../episodes.jsonl"
SCENARIOS = ("low", "medium", "high", "curb")
METHODS = ("terp", "terp_no_attention", "ego_graph", "dwa")


def episodes(path: Path) -> dict[str, dict]:
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    return {r["key"]: r for r in rows}


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE
    lidar, truth = episodes(folder / "episodes.jsonl"), episodes(GROUND_TRUTH)
    head = [f"{s} {k}" for k in ("H", "C") for s in SCENARIOS]
    print("| method, maps | " + " | ".join(head) + " | hazard | clear | failures |")
    print("|---" * (len(head) + 4) + "|")
    paired = {}
    for method in METHODS:
        keys = sorted(k for k, r in lidar.items() if r["method"] == method and k in truth)
        if not keys:
            continue
        for label, source in (("ground truth", truth), ("LiDAR", lidar)):
            rs = [source[k] for k in keys]
            cells = []
            for kind in ("hazard", "clear"):
                for s in SCENARIOS:
                    sub = [r for r in rs if r["scenario"] == s and r["line"]["kind"] == kind]
                    cells.append(f"{sum(r['success'] for r in sub)}/{len(sub)}")
            totals = [
                sum(r["success"] for r in rs if r["line"]["kind"] == kind)
                for kind in ("hazard", "clear")
            ]
            counts = [sum(r["line"]["kind"] == kind for r in rs) for kind in ("hazard", "clear")]
            causes = collections.Counter(r["outcome"] for r in rs if not r["success"])
            print(
                f"| {method}, {label} | " + " | ".join(cells)
                + f" | {totals[0]}/{counts[0]} | {totals[1]}/{counts[1]} | "
                + ", ".join(f"{c} {n}" for c, n in causes.most_common()) + " |"
            )  # fmt: skip
        only_lidar = sum(lidar[k]["success"] and not truth[k]["success"] for k in keys)
        only_truth = sum(truth[k]["success"] and not lidar[k]["success"] for k in keys)
        paired[method] = (len(keys), only_lidar, only_truth)
    print()
    for method, (n, only_lidar, only_truth) in paired.items():
        print(
            f"- {method}: {n} paired tasks; arrived only with LiDAR maps {only_lidar}, "
            f"only with ground-truth maps {only_truth}"
        )


if __name__ == "__main__":
    main()
