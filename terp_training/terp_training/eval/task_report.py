"""``terp-tasks``: the benchmark's terrains and tasks, without driving anything.

    terp-tasks --split validation --episodes 30 --out results/validation

Writes ``tasks.md`` (per scenario: the hazard statistics of its terrains and the straight-line
statistics of its tasks, eval.tasks) and ``terrains.png`` (each scenario's first two episodes:
a hazard line with the oracle's path around it, then a clear line), from the terrain alone.
The same episodes terp-eval drives.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from tqdm import tqdm

from terp_training.eval import table
from terp_training.eval.figures import shade_terrain
from terp_training.eval.runner import SCENARIOS, make_jobs
from terp_training.eval.tasks import (
    BenchmarkEpisode,
    OracleParams,
    benchmark_episode,
    oracle_costs,
    oracle_path,
)
from terp_training.protocol import SPLITS


def episodes(split: str, scenarios: list[str], count: int, progress: bool = True):
    """(scenario, index, seed, BenchmarkEpisode) of every episode terp-eval drives."""
    jobs = make_jobs(["dwa"], scenarios, count, split)
    for job in tqdm(jobs, desc="tasks", unit="task", disable=not progress):
        yield job, benchmark_episode(job.scenario, job.seed, job.index)


def terrain_stats(terrain) -> dict[str, float]:
    """What makes one terrain dangerous, from its heights alone."""
    slope = terrain.slope_deg()
    h = terrain.heights
    step = max(np.abs(np.diff(h, axis=0)).max(), np.abs(np.diff(h, axis=1)).max())
    return {
        "gain": terrain.elevation_gain,
        "steep": float(np.mean(slope > 30.0)) * 100,
        "impassable": float(np.mean(np.isinf(oracle_costs(terrain, OracleParams(edge_margin=0)))))
        * 100,
        "step": float(step),
    }


def markdown(rows: list[dict[str, Any]], terrains: dict[str, list[dict[str, float]]]) -> str:
    lines = ["## The scenarios' terrains", ""]
    lines.append(
        "Per scenario, over its episodes' terrains: elevation gain (max - min), the share of the "
        "area steeper than the 30 deg stability limit, the share the oracle may not drive "
        "(steeper than 25 deg or by a step above the 0.136 m clearance, grown by 0.45 m; the "
        "edge margin not counted), and the "
        "largest step between neighbouring samples: median [min, max]."
    )
    lines += ["", "| scenario | terrains | gain m | steeper than 30 deg % | impassable % | "
              "largest step m |", "|---|---|---|---|---|---|"]  # fmt: skip
    for s, group in terrains.items():

        def spread(key: str, digits: int, group=group) -> str:
            return table.median_range([g[key] for g in group], digits)

        lines.append(
            f"| {table.SCENARIO_LABELS[s]} | {len(group)} | {spread('gain', 2)} | "
            f"{spread('steep', 1)} | {spread('impassable', 1)} | {spread('step', 2)} |"
        )
    return "\n".join(lines) + "\n\n" + table.tasks_markdown(rows)


def figure(chosen: dict[str, list[BenchmarkEpisode]], path: Path) -> Path:
    """Row 0: each scenario's episode 0 (a hazard on the line, with the oracle's path); row 1:
    its episode 1 (a clear line). Each on its own terrain."""
    scenarios = [s for s in chosen if chosen[s]]
    rows = max(len(chosen[s]) for s in scenarios)
    fig, axes = plt.subplots(
        rows, len(scenarios), figsize=(5.2 * len(scenarios), 5.2 * rows),
        constrained_layout=True, squeeze=False,
    )  # fmt: skip
    for col, s in enumerate(scenarios):
        for row in range(rows):
            ax = axes[row][col]
            if row >= len(chosen[s]):
                ax.set_axis_off()
                continue
            e = chosen[s][row]
            shade_terrain(ax, e.terrain)
            t, line = e.task.task, e.task.line
            what = "hazard on the line" if line.hazard else "clear line"
            ax.plot(*zip(t.start, t.goal, strict=True), "r--" if line.hazard else "b--", lw=2,
                    label=f"{what}: tilt {line.max_tilt_deg:.0f} deg, protrusion "
                    f"{line.max_protrusion_m:.2f} m")  # fmt: skip
            if line.hazard:
                path_xy = oracle_path(e.terrain, t.start, t.goal)
                if path_xy is not None:
                    ax.plot(path_xy[:, 0], path_xy[:, 1], "k-", lw=1.5, label="oracle path")
            ax.plot(*t.start, "ko", ms=7)
            ax.plot(*t.goal, "k*", ms=14)
            variant = f", variant {e.terrain.variant}" if e.terrain.variant else ""
            ax.set(
                title=f"{table.SCENARIO_LABELS[s]}, episode {row}: seed {e.terrain.seed}"
                f"{variant}, gain {e.terrain.elevation_gain:.1f} m",
                xlabel="x [m]",
                ylabel="y [m]",
            )
            ax.legend(loc="lower left", fontsize=8)
    fig.suptitle("The first two benchmark episodes of each scenario (red shade: slope > 30 deg; "
                 "o start, * goal)")  # fmt: skip
    fig.savefig(path, dpi=60)
    plt.close(fig)
    return Path(path)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="terp-tasks", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--split", choices=SPLITS, default="validation")
    p.add_argument("--episodes", type=int, default=30, help="per scenario")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error("--episodes must be >= 1")
    rows: list[dict[str, Any]] = []
    terrains: dict[str, list[dict[str, float]]] = {s: [] for s in SCENARIOS}
    chosen: dict[str, list[BenchmarkEpisode]] = {s: [] for s in SCENARIOS}
    for job, e in episodes(args.split, list(SCENARIOS), args.episodes, not args.no_progress):
        rows.append({"scenario": job.scenario, "seed": job.seed, "line": e.task.as_dict()})
        terrains[job.scenario].append(terrain_stats(e.terrain))
        if job.index < 2:
            chosen[job.scenario].append(e)
    args.out.mkdir(parents=True, exist_ok=True)
    text = f"# The {args.split} block's tasks, {args.episodes} per scenario (terp-tasks)\n\n"
    text += markdown(rows, terrains)
    (args.out / "tasks.md").write_text(text)
    figure(chosen, args.out / "terrains.png")
    print(text)
    print(f"{args.out / 'tasks.md'}\n{args.out / 'terrains.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
