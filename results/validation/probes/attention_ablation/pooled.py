"""The three masks pooled over both maps (true terrain and LiDAR, 480 tasks each): arrivals on
hazard and clear lines, and each pair of masks with the exact McNemar p of their paired
arrivals (terp_training.stats).

    .venv/bin/python results/validation/probes/attention_ablation/pooled.py
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

from terp_training.stats import mcnemar

HERE = Path(__file__).resolve().parent
RUNS = {  # mask: (folder, method) per map
    "uniform": ("pair", "terp_no_attention"),
    "shipped": ("pair", "terp"),
    "tilt": ("tilt", "terp"),
}


def arrivals(mask: str) -> dict[str, bool]:
    """{map/task: arrived} of `mask` over both maps."""
    run, method = RUNS[mask]
    out = {}
    for perception in ("ground_truth", "lidar"):
        for line in (HERE / f"{perception}_{run}" / "episodes.jsonl").read_text().splitlines():
            r = json.loads(line)
            if r["method"] == method:
                out[f"{perception}/{r['key'].split('/', 1)[1]}/{r['line']['kind']}"] = r["success"]
    return out


def main() -> None:
    runs = {mask: arrivals(mask) for mask in RUNS}
    for mask, run in runs.items():
        hazard = sum(v for k, v in run.items() if k.endswith("/hazard"))
        clear = sum(v for k, v in run.items() if k.endswith("/clear"))
        print(f"{mask}: {hazard} hazard + {clear} clear arrivals of {len(run)} tasks")
    for a, b in itertools.combinations(runs, 2):
        if runs[a].keys() != runs[b].keys():
            raise SystemExit(f"{a} and {b} hold other tasks")
        only_a = sum(runs[a][k] and not runs[b][k] for k in runs[a])
        only_b = sum(runs[b][k] and not runs[a][k] for k in runs[a])
        print(f"{a} against {b}: only {a} {only_a}, only {b} {only_b}, "
              f"exact McNemar p = {mcnemar(only_a, only_b):.3g}")  # fmt: skip


if __name__ == "__main__":
    main()
