"""The TERP runs behind issue 22's defaults, side by side: success on the hazard and the
clear-line tasks of each scenario, failure causes, and the medians over successes.

Run from the repository root: ``.venv/bin/python results/validation/probes/issue22/compare.py``
(prints the Markdown table of README.md). Every folder is one ``terp-eval --split validation
--episodes 30 --perception ground_truth`` run; its settings.json says which code and parameters.
"""

from __future__ import annotations

import collections
import json
import statistics
from pathlib import Path

HERE = Path(__file__).parent
SCENARIOS = ("low", "medium", "high", "curb")
# (label, folder with episodes.jsonl, method key)
RUNS = (
    ("before (2d6200a)", "../before_issue22", "terp"),
    ("steps + tilt + recovery (402b1a9)", "recov", "terp"),
    ("+ path tilt, leave inflation (80514f1)", "ptilt", "terp"),
    ("same, classic velocity choice", "classic", "terp"),
    ("same, back off 1.2 m, trap cost 100", "back1", "terp"),
    ("same, progress_weight 5", "prog5", "terp"),
    ("back off 1.2 m, trap 100, progress 5", "b1p5", "terp"),
    ("back off 1.2 m, trap 100, progress 2", "b1p2", "terp"),
    ("before (2d6200a), TERP w/o attention", "../before_issue22", "terp_no_attention"),
    ("80514f1, TERP w/o attention", "ptilt", "terp_no_attention"),
    ("before (2d6200a), DWA", "../before_issue22", "dwa"),
    ("402b1a9, DWA (footprint by cell squares)", "recov", "dwa"),
)


def rows(folder: str, method: str) -> list[dict]:
    path = HERE / folder / "episodes.jsonl"
    if not path.exists():
        return []
    out = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    return [r for r in out if r["method"] == method]


def median(values: list[float]) -> str:
    return f"{statistics.median(values):.2f}" if values else "-"


def main() -> None:
    head = [f"{s} H" for s in SCENARIOS] + [f"{s} C" for s in SCENARIOS]
    print(
        "| run | "
        + " | ".join(head)
        + " | hazard | clear | norm. length C | CEG C [m] | failures |"
    )
    print("|---" * (len(head) + 6) + "|")
    for label, folder, method in RUNS:
        rs = rows(folder, method)
        if not rs:
            continue
        cells = []
        for kind in ("hazard", "clear"):
            for s in SCENARIOS:
                sub = [r for r in rs if r["scenario"] == s and r["line"]["kind"] == kind]
                cells.append(f"{sum(r['success'] for r in sub)}/{len(sub)}")
        hazard = [r for r in rs if r["line"]["kind"] == "hazard"]
        clear = [r for r in rs if r["line"]["kind"] == "clear"]
        arrived = [r for r in clear if r["success"]]
        causes = collections.Counter(r["outcome"] for r in rs if not r["success"])
        print(
            f"| {label} | " + " | ".join(cells)
            + f" | {sum(r['success'] for r in hazard)}/{len(hazard)}"
            + f" | {sum(r['success'] for r in clear)}/{len(clear)}"
            + f" | {median([r['normalized_length'] for r in arrived])}"
            + f" | {median([r['ceg_m'] for r in arrived])}"
            + " | " + ", ".join(f"{k} {v}" for k, v in causes.most_common()) + " |"
        )  # fmt: skip


if __name__ == "__main__":
    main()
