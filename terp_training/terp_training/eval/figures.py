"""Benchmark figures: success on the hazard and the clear-line subsets with their intervals,
every method's trajectory on the same terrains (paper Fig. 3) and TERP's perception and
planning panels on one step (paper Fig. 2: E_N, A, C, arc and waypoint).

``python -m terp_training.eval.figures FOLDER`` re-draws FOLDER/success.png from its
episodes.jsonl (no episode is driven)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LightSource, ListedColormap

from terp_training import core
from terp_training.eval import table
from terp_training.eval.methods import METHODS, Terp
from terp_training.eval.runner import Results
from terp_training.eval.scenarios import scenario_family
from terp_training.eval.table import SCENARIO_LABELS
from terp_training.eval.tasks import benchmark_episode
from terp_training.sim.navigation import NavigationSim
from terp_training.sim.terrain import Terrain, TerrainParams

# The paper's colours (Fig. 3): TERP pink, without attention yellow, Attn-DRL violet,
# ego-graph orange, ego-graph+ green, DWA blue.
COLOURS = {
    "terp": "#e64980",
    "terp_no_attention": "#fab005",
    "attn_drl": "#7048e8",
    "ego_graph": "#fd7e14",
    "ego_graph_plus": "#2f9e44",
    "dwa": "#1c7ed6",
    "straight_line": "#868e96",
    "oracle": "#212529",
}


def success(by_subset: dict[str, dict[tuple[str, str], dict[str, Any]]], path: Path) -> Path:
    """Success [%] per scenario and method from table.summaries(), one panel per subset (hazard
    on the line, clear line), bars with their Wilson 95 % intervals: the benchmark's question at
    a glance."""
    names = [n for n in ("hazard", "clear") if by_subset.get(n)]
    if not names:
        names = ["all"]
    fig, axes = plt.subplots(1, len(names), figsize=(7 * len(names), 4.8), squeeze=False,
                             constrained_layout=True)  # fmt: skip
    for ax, name in zip(axes[0], names, strict=True):
        part = by_subset[name]
        methods = [m for m in METHODS if m in {k for k, _ in part}]
        scenarios = [s for s in SCENARIO_LABELS if s in {k for _, k in part}]
        width = 0.8 / max(len(methods), 1)
        for i, m in enumerate(methods):
            x = np.arange(len(scenarios)) + (i - (len(methods) - 1) / 2) * width
            est = [part.get((m, s), {}).get("success") for s in scenarios]
            value = np.array([e.value if e else np.nan for e in est])
            low = np.array([e.low if e else np.nan for e in est])
            high = np.array([e.high if e else np.nan for e in est])
            ax.bar(x, value, width, color=COLOURS.get(m, "grey"), label=METHODS[m].label)
            ax.errorbar(x, value, yerr=[value - low, high - value], fmt="none", ecolor="k",
                        elinewidth=0.8, capsize=2)  # fmt: skip
        n = max((g["episodes"] for g in part.values()), default=0)
        title = {"hazard": "hazard on the straight line", "clear": "clear straight line"}
        ax.set(title=f"{title.get(name, 'all tasks')} ({n} per cell)", ylabel="success [%]",
               ylim=(0, 105), xticks=range(len(scenarios)),
               xticklabels=[SCENARIO_LABELS[s] for s in scenarios])  # fmt: skip
        ax.grid(axis="y", alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=8)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def shade_terrain(ax, terrain: Terrain) -> None:
    x0, x1, y0, y1 = terrain.extent
    shade = LightSource(azdeg=315, altdeg=45).shade(
        terrain.heights, cmap=plt.get_cmap("terrain"), vert_exag=2.0, blend_mode="soft"
    )
    ax.imshow(shade, origin="lower", extent=(x0, x1, y0, y1))
    steep = np.ma.masked_where(terrain.slope_deg() <= 30, np.ones(terrain.shape))
    ax.imshow(
        steep, origin="lower", extent=(x0, x1, y0, y1), cmap=ListedColormap(["red"]), alpha=0.35
    )


def trajectories(rows: list[dict[str, Any]], path: Path, index: int = 0) -> Path:
    """One panel per scenario: episode `index`'s terrain with every method's trajectory."""
    chosen = [r for r in rows if r.get("index") == index and "trajectory" in r]
    scenarios = [s for s in SCENARIO_LABELS if any(r["scenario"] == s for r in chosen)]
    if not scenarios:
        raise ValueError(f"no recorded trajectories of episode {index}")
    fig, axes = plt.subplots(
        1, len(scenarios), figsize=(6 * len(scenarios), 6), constrained_layout=True, squeeze=False
    )
    for ax, scenario in zip(axes[0], scenarios, strict=True):
        group = [r for r in chosen if r["scenario"] == scenario]
        terrain = Terrain.generate(
            scenario_family(scenario),
            group[0]["seed"],
            TerrainParams(),
            group[0]["line"]["variant"],
        )
        shade_terrain(ax, terrain)
        for key in METHODS:
            for r in (r for r in group if r["method"] == key):
                t = r["trajectory"]
                ax.plot(t["x"], t["y"], color=COLOURS[key], lw=2,
                        label=f"{METHODS[key].label}: {r['outcome']}")  # fmt: skip
                ax.plot(t["x"][-1], t["y"][-1], "x", color=COLOURS[key], ms=9, mew=2.5)
        ax.plot(*group[0]["start"], "ko", ms=8)
        ax.plot(*group[0]["goal"], "k*", ms=16)
        ax.set(
            title=f"{SCENARIO_LABELS[scenario]}: seed {group[0]['seed']}, gain "
            f"{terrain.elevation_gain:.1f} m",
            xlabel="x [m]",
            ylabel="y [m]",
        )
        ax.legend(loc="lower left", fontsize=7)
    fig.suptitle("Every method on the same held-out terrains (o start, * goal, x end; "
                 "red: slope > 30 deg)")  # fmt: skip
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return Path(path)


def terp_panels(
    sim: NavigationSim,
    method: Terp,
    seed: int,
    scenario: str,
    path: Path,
    index: int = 0,
    steps: int = 30,
) -> Path:
    """Drives TERP `steps` control steps into benchmark episode `index` (terrain seed `seed`),
    then draws E_N, A, C (lethal red) and the exploration arc's candidates, least-cost path and
    waypoint on C (robot frame)."""
    episode = benchmark_episode(scenario, seed, index, sim.config.terrain, sim.config.task)
    step = sim.reset(episode.rng, terrain=episode.terrain, task=episode.task.task)
    method.start(sim)
    for _ in range(steps):
        if sim.done:
            break
        step = sim.step(*method.act(sim, step))
    frame = step.frame
    n = frame.cost_scaled.shape[0]
    res = sim.perception.resolution
    goal_cell = sim.perception.mapping(step.state).cell_coordinates(sim.task.goal)
    plan = core.select_waypoint(frame.cost_scaled, frame.lethal, res, (n // 2, n // 2), goal_cell)
    fig, axes = plt.subplots(1, 4, figsize=(22, 5.4), constrained_layout=True)
    panels = (
        (frame.normalized_elevation, "E_N [m] (Eq. 3)", "viridis"),
        (frame.attention, "attention A (Eq. 7)", "magma"),
        (frame.cost_scaled, "cost-map C (0..100, red: lethal)", "gray"),
        (frame.cost_scaled, f"arc candidates, path, waypoint ({plan['status']})", "gray"),
    )
    for k, (ax, (grid, title, cmap)) in enumerate(zip(axes, panels, strict=True)):
        im = ax.imshow(grid, cmap=cmap)
        fig.colorbar(im, ax=ax, shrink=0.8)
        if k >= 2:
            red = np.ma.masked_where(~frame.lethal, np.ones_like(grid))
            ax.imshow(red, cmap=ListedColormap(["red"]), alpha=0.6)
        ax.plot(n // 2, n // 2, "c^", ms=10)
        ax.set(title=title, xlabel="col (left <-)", ylabel="row (ahead ^)")
    ax = axes[3]
    if len(plan["candidates"]):
        ax.plot(plan["candidates"][:, 1], plan["candidates"][:, 0], "y.", ms=6, label="arc")
    if len(plan["path"]):
        ax.plot(plan["path"][:, 1], plan["path"][:, 0], "g-", lw=2, label="least-cost path")
    if plan["ok"]:
        ax.plot(plan["waypoint"][1], plan["waypoint"][0], "g*", ms=16, label="waypoint")
    ax.legend(loc="lower left", fontsize=8)
    fig.suptitle(f"TERP on {SCENARIO_LABELS[scenario]} seed {seed}, after {steps} steps "
                 f"(attention: {Path(method.attention).name})")  # fmt: skip
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return Path(path)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="re-draw FOLDER/success.png")
    parser.add_argument("folder", type=Path, help="a terp-eval results folder")
    folder = parser.parse_args(argv).folder
    rows = Results(folder).load()
    if not rows:
        parser.error(f"no episodes in {folder / 'episodes.jsonl'}")
    print(success(table.summaries(rows), folder / "success.png"))


if __name__ == "__main__":
    main()
