"""Is the learned attention more than a constant? Masks of the trained, the initial (untrained)
and a uniform attention on held-out terrains, all through the C++ cost-map core.

Elevation maps are taken every `every` steps along a heading controller's drive through
held-out episodes (ground-truth E). For each map and each attention model the core computes
A, the cost-map C = E_N * A on 0..100 and its lethal cells; the report compares them:

- ``cv``: std / mean of A over the map (0 for a uniform mask);
- ``corr_*``: Pearson correlations of A with the other masks and with E_N;
- ``lethal_iou_vs_uniform``: overlap of the lethal cells with those of the uniform mask (1: the
  attention changes no lethal decision);
- ``cost_change_vs_uniform``: mean |C - C_uniform| on the 0..100 scale.

The figure (like paper Fig. 2b) shows E_N, both masks and both cost-maps for a few maps.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

from terp_training import core
from terp_training.sim.navigation import NavigationSim, SimConfig
from terp_training.train.heldout import HeldOutEpisode, on_held_out_terrain


def collect_elevations(
    config: SimConfig, episodes: list[HeldOutEpisode], every: int = 40, limit: int = 400
) -> list[dict[str, Any]]:
    """(E, observed, family, seed, step) along a heading controller's drive per episode."""
    sim = NavigationSim(config)
    maps = []
    try:
        for episode in episodes:
            step = on_held_out_terrain(
                lambda terrain, e=episode: sim.reset(
                    np.random.default_rng(e.seed), terrain=terrain
                ),
                episode,
                config.terrain,
            )
            k = 0
            while not sim.done and k < limit:
                if k % every == 0:
                    e, observed = sim.perception.ground_truth_elevation(step.state)
                    maps.append(
                        {"E": e, "observed": observed, "family": episode.family, "step": k}
                        | {"seed": episode.seed}
                    )
                # Heading controller: 0.6 m/s, turn rate proportional to alpha_goal.
                step = sim.step(0.6, float(np.clip(1.5 * step.alpha_goal, -0.4, 0.4)))
                k += 1
    finally:
        sim.close()
    return maps


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a.ravel() - a.mean(), b.ravel() - b.mean()
    denominator = float(np.linalg.norm(a) * np.linalg.norm(b))
    return float(a @ b / denominator) if denominator > 0 else 0.0


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / union) if union else 1.0


def compare(
    maps: list[dict[str, Any]], models: dict[str, str], costmap_params: dict[str, Any]
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Per-map statistics and the frames ({name: TerrainFrame}) of each map. `models` maps a
    name to an attention_model value (a .pt path or "uniform"); it must contain "uniform"."""
    costmaps = {
        name: core.TerrainCostmap({**costmap_params, "attention_model": model})
        for name, model in models.items()
    }
    stats, frames = [], []
    for m in maps:
        f = {name: c.compute_from_elevation(m["E"], m["observed"]) for name, c in costmaps.items()}
        e_n = np.asarray(f["uniform"].normalized_elevation)
        row: dict[str, Any] = {k: m[k] for k in ("family", "seed", "step")}
        for name in models:
            a = np.asarray(f[name].attention, dtype=np.float64)
            row[f"{name}_cv"] = float(a.std() / a.mean()) if a.mean() > 0 else 0.0
            row[f"{name}_corr_E_N"] = _corr(a, e_n)
            row[f"{name}_lethal_fraction"] = float(np.mean(f[name].lethal))
            if name != "uniform":
                row[f"{name}_lethal_iou_vs_uniform"] = _iou(f[name].lethal, f["uniform"].lethal)
                row[f"{name}_cost_change_vs_uniform"] = float(
                    np.mean(np.abs(np.asarray(f[name].cost_scaled) - f["uniform"].cost_scaled))
                )
        if "trained" in f and "initial" in f:
            row["corr_trained_initial"] = _corr(
                np.asarray(f["trained"].attention), np.asarray(f["initial"].attention)
            )
        stats.append(row)
        frames.append(f)
    return stats, frames


def medians(stats: list[dict[str, Any]]) -> dict[str, float]:
    keys = [k for k, v in stats[0].items() if isinstance(v, float)]
    return {k: float(np.median([s[k] for s in stats])) for k in keys}


def map_panel(fig, ax, grid: np.ndarray, cmap: str, title: str | None = None) -> None:
    """One robot-centred grid as an image with its colour bar and the robot marked. The grid
    convention (grid.h): row 0 at the top is the farthest ahead, so the image shows the robot at
    cell (n/2, n/2) facing up, its left on the left."""
    image = ax.imshow(grid, cmap=cmap)
    centre = grid.shape[0] // 2
    ax.plot([centre], [centre], "w^", ms=6)
    fig.colorbar(image, ax=ax, fraction=0.046)
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def draw(path: Path, stats, frames, picks: list[int]) -> Path:
    """Rows: chosen maps; columns: E_N, initial A, trained A, C uniform, C trained."""
    columns = [
        ("E_N [m]", lambda f: f["uniform"].normalized_elevation, "terrain"),
        ("A, initial network", lambda f: f["initial"].attention, "viridis"),
        ("A, trained network", lambda f: f["trained"].attention, "viridis"),
        ("C, uniform A (red: lethal)", lambda f: f["uniform"].cost_scaled, "magma"),
        ("C, trained A (red: lethal)", lambda f: f["trained"].cost_scaled, "magma"),
    ]
    fig, axes = plt.subplots(len(picks), len(columns), figsize=(3.2 * len(columns), 3 * len(picks)))
    axes = np.atleast_2d(axes)
    for r, i in enumerate(picks):
        f = frames[i]
        for c, (title, get, cmap) in enumerate(columns):
            ax = axes[r, c]
            map_panel(fig, ax, np.asarray(get(f)), cmap, title if r == 0 else None)
            if "lethal" in title:
                key = "uniform" if "uniform" in title else "trained"
                lethal = np.ma.masked_where(~f[key].lethal, np.ones_like(f[key].cost_scaled))
                ax.imshow(lethal, cmap=ListedColormap(["red"]), alpha=0.8, vmin=0, vmax=1)
        s = stats[i]
        axes[r, 0].set_ylabel(f"{s['family']} (step {s['step']})", fontsize=9)
    fig.suptitle("Where the trained attention looks (robot at the centre, facing up)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
