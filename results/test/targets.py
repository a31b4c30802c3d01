"""Issue 22's targets, read off terp-eval's summary.json: per scenario, TERP's success on the
hazard and the clear-line subsets against the best baseline's, its CEG over successes on the
hazard subset against DWA's, its normalised length on clear lines (the mean over all their
episodes, as terp-eval's table gives it); with a second folder (the LiDAR run of the same
tasks), TERP's success there against the first folder's on the tasks both drove, paired.

Run from the repository root: ``python3 results/test/targets.py results/test
[results/test_lidar]`` (prints Markdown). The baselines are the paper's: DWA, the ego-graph,
ego-graph+ and the end-to-end Attn-DRL (those of them the folder has); TERP without attention
is TERP's ablation, shown beside TERP, not a baseline.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

SCENARIOS = ("low", "medium", "high", "curb")
BASELINES = ("dwa", "ego_graph", "ego_graph_plus", "attn_drl")
TERPS = ("terp", "terp_no_attention")


def load(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text())


def success(summary: dict, method: str, scenario: str, subset: str | None) -> float | None:
    key = f"{method}/{scenario}" + (f"/{subset}" if subset else "")
    return summary[key]["success"]["value"] if key in summary else None


def best_baseline(summary: dict, scenario: str, subset: str) -> tuple[str, float]:
    rates = [(m, success(summary, m, scenario, subset)) for m in BASELINES]
    return max(((m, r) for m, r in rates if r is not None), key=lambda mr: mr[1])


def metric(summary: dict, key: str, name: str) -> float | None:
    entry = summary.get(key, {}).get(name)
    return None if entry is None or entry.get("n", 0) == 0 else entry["value"]


def fmt(x: float | None, digits: int = 0) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def main() -> None:
    folder = Path(sys.argv[1])
    summary = load(folder)
    print("| scenario | TERP | TERP without attention | best baseline | TERP - best | target |")
    print("|---|---|---|---|---|---|")
    for subset, need in (("hazard", 25.0), ("clear", -5.0)):
        for s in SCENARIOS:
            name, best = best_baseline(summary, s, subset)
            terp = success(summary, "terp", s, subset)
            ablation = success(summary, "terp_no_attention", s, subset)
            gap = terp - best
            verdict = "met" if gap >= need else "not met"
            print(
                f"| {s}, {subset} lines | {fmt(terp)} % | {fmt(ablation)} % "
                f"| {name} {fmt(best)} % | {gap:+.0f} | {verdict} (>= {need:+.0f}) |"
            )
    print()
    print(
        "| scenario | TERP CEG, hazard successes [m] (n) | DWA CEG [m] (n) | TERP length, clear |"
    )
    print("|---|---|---|---|")
    for s in SCENARIOS:
        cells = []
        for m in ("terp", "dwa"):
            key = f"{m}/{s}/hazard"
            n = summary.get(key, {}).get("ceg", {}).get("n", 0)
            cells.append(f"{fmt(metric(summary, key, 'ceg'), 2)} ({n})")
        length = metric(summary, f"terp/{s}/clear", "length")
        print(f"| {s} | {cells[0]} | {cells[1]} | {fmt(length, 2)} |")
    if len(sys.argv) > 2:
        print()
        print("| scenario | tasks | TERP, first folder | TERP, second folder | difference | "
              "only first / only second |")  # fmt: skip
        print("|---|---|---|---|---|---|")
        first, second = episodes(folder), episodes(Path(sys.argv[2]))
        for s in SCENARIOS:
            keys = [k for k, r in second.items()
                    if r["method"] == "terp" and r["scenario"] == s and k in first]  # fmt: skip
            a = 100 * sum(first[k]["success"] for k in keys) / len(keys)
            b = 100 * sum(second[k]["success"] for k in keys) / len(keys)
            only = [sum(x[k]["success"] and not y[k]["success"] for k in keys)
                    for x, y in ((first, second), (second, first))]  # fmt: skip
            print(f"| {s} | {len(keys)} | {a:.0f} % | {b:.0f} % | {b - a:+.0f} | "
                  f"{only[0]} / {only[1]} |")  # fmt: skip


def episodes(folder: Path) -> dict[str, dict]:
    """episodes.jsonl by episode key (method/scenario/seed: the same task in every folder)."""
    lines = (folder / "episodes.jsonl").read_text().splitlines()
    return {r["key"]: r for r in map(json.loads, filter(str.strip, lines))}


if __name__ == "__main__":
    main()
