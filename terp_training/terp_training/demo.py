"""``make demo``: the TERP cost-map chain on a synthetic uneven terrain, with a figure.

A simulated VLP-16 scans a seeded synthetic terrain from a few poses along a short drive; every
scan goes through the C++ cost-map core (PCL voxel filter, OctoMap, elevation map, E_N, attention,
cost-map), the planner core picks the least-cost waypoint towards a goal (Eq. 13-15), and the
last frame is drawn: the terrain with the drive, E, E_N, A, and C with the arc, the waypoint and
its least-cost path.
Until the simulator and the trained model arrive, this is the main job.

    python -m terp_training.demo --out out/demo [--attention-model FILE|uniform] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

from terp_training import core

REPO = Path(__file__).resolve().parents[2]
SHIPPED_ATTENTION = REPO / "models" / "attention.pt"
FIXTURE_ATTENTION = REPO / "test" / "fixtures" / "attention_fixture.pt"

TERRAIN_SIZE = 60.0  # m, square, centred on the world origin
TERRAIN_RES = 0.1  # m per height sample
SENSOR_HEIGHT = 0.6  # m above the ground (VLP-16 on a Husky)
GRID_RES = 0.5  # m/cell, the cost-map core's default
GOAL = (22.0, 14.0)  # m, world frame


def synthetic_terrain(seed: int) -> np.ndarray:
    """Heights [m] on a TERRAIN_SIZE square at TERRAIN_RES: rolling hills, a ridge and a curb."""
    rng = np.random.default_rng(seed)
    n = int(TERRAIN_SIZE / TERRAIN_RES)
    y, x = np.mgrid[0:n, 0:n] * TERRAIN_RES - TERRAIN_SIZE / 2
    heights = np.zeros((n, n))
    for _ in range(8):
        cx, cy = rng.uniform(-20, 20, size=2)
        amplitude, width = rng.uniform(0.4, 1.6), rng.uniform(2.0, 5.0)
        heights += amplitude * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * width**2))
    heights += 0.8 * np.exp(-(((x + y) / np.sqrt(2) - 6.0) ** 2) / 2.0)  # a diagonal ridge
    heights += np.where((y > -4.0) & (y < -3.0) & (x > -2.0), 0.25, 0.0)  # a kerb, 0.25 m
    return heights.astype(np.float32)


def ground_height(heights: np.ndarray, x: float, y: float) -> float:
    """Nearest height sample at world (x, y) [m]."""
    i = round((y + TERRAIN_SIZE / 2) / TERRAIN_RES)
    j = round((x + TERRAIN_SIZE / 2) / TERRAIN_RES)
    return float(heights[i, j])


def default_attention_model() -> tuple[str, str]:
    """(path, label): the shipped model if present, else the untrained test fixture."""
    if SHIPPED_ATTENTION.exists():
        return str(SHIPPED_ATTENTION), "shipped Attn-DRL attention"
    return str(FIXTURE_ATTENTION), "untrained test fixture"


def run(out: Path, attention_model: str | None, seed: int) -> dict[str, object]:
    out.mkdir(parents=True, exist_ok=True)
    model, label = default_attention_model()
    if attention_model is not None:
        model, label = attention_model, attention_model
    heights = synthetic_terrain(seed)
    costmap = core.TerrainCostmap({"attention_model": model})

    yaw = 0.5
    drive = [(-6.0 + 1.5 * k * np.cos(yaw), -3.0 + 1.5 * k * np.sin(yaw)) for k in range(5)]
    started = time.perf_counter()
    points = 0
    for x, y in drive:
        z = ground_height(heights, x, y)
        scan = core.simulate_scan(
            heights,
            -TERRAIN_SIZE / 2,
            -TERRAIN_SIZE / 2,
            TERRAIN_RES,
            (x, y, z + SENSOR_HEIGHT, yaw),
            range_noise=0.01,
            seed=seed,
        )
        points += len(scan)
        costmap.add_cloud(scan, (x, y, z, yaw))
    x, y = drive[-1]
    pose = (x, y, ground_height(heights, x, y), yaw)
    frame = costmap.compute(pose)
    waypoint = core.select_waypoint(
        frame.cost_scaled, frame.lethal, GRID_RES, robot_cell(frame), goal_cell(frame, pose)
    )
    wall = time.perf_counter() - started

    metrics = {
        "attention_model": label,
        "scans": len(drive),
        "points": points,
        "observed_fraction": float(frame.observed.mean()),
        "lethal_cells": int(frame.lethal.sum()),
        "cost_mean_0_100": float(frame.cost_scaled.mean()),
        "goal_world": GOAL,
        "waypoint_status": waypoint["status"],
        "waypoint_cell": waypoint["waypoint"],
        "r_explore_m": waypoint["r_explore"],
        "path_cost": waypoint["path_cost"],
        "last_frame_ms": frame.timings,
        "wall_s_including_scan_simulation": round(wall, 3),
    }
    figure = out / "costmap.png"
    draw(figure, heights, drive, pose, frame, waypoint, label)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    metrics["figure"] = str(figure)
    return metrics


def robot_cell(frame) -> tuple[int, int]:
    n = frame.elevation.shape[0]
    return n // 2, n // 2


def goal_cell(frame, pose) -> tuple[float, float]:
    """The world goal GOAL in fractional (row, col) of the heading-aligned grid."""
    n = frame.elevation.shape[0]
    dx, dy = GOAL[0] - pose[0], GOAL[1] - pose[1]
    c, s = np.cos(pose[3]), np.sin(pose[3])
    forward, left = c * dx + s * dy, -s * dx + c * dy
    return n // 2 - forward / GRID_RES, n // 2 - left / GRID_RES


def to_robot_frame(cells: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(left, forward) [m] of (row, col) cells, for plotting on the heading-aligned panels."""
    cells = np.asarray(cells, dtype=float).reshape(-1, 2)
    return (n // 2 - cells[:, 1]) * GRID_RES, (n // 2 - cells[:, 0]) * GRID_RES


def draw(path: Path, heights, drive, pose, frame, waypoint, label: str) -> None:
    n = frame.elevation.shape[0]
    res = GRID_RES
    half = n / 2 * res
    # Heading-aligned grids: row 0 ahead, column 0 left; extent in robot-frame metres.
    extent = (half + res / 2, -half + res / 2, -half + res / 2, half + res / 2)  # left..right
    fig, axes = plt.subplots(1, 5, figsize=(24, 5), constrained_layout=True)
    t = axes[0].imshow(
        heights,
        origin="lower",
        extent=(-TERRAIN_SIZE / 2, TERRAIN_SIZE / 2, -TERRAIN_SIZE / 2, TERRAIN_SIZE / 2),
        cmap="terrain",
    )
    xs, ys = zip(*drive, strict=True)
    axes[0].plot(xs, ys, "k.-", label="scan poses")
    corners = np.array([[half, half], [half, -half], [-half, -half], [-half, half], [half, half]])
    c, s = np.cos(pose[3]), np.sin(pose[3])
    world = corners @ np.array([[c, s], [-s, c]]) + np.array(pose[:2])
    axes[0].plot(world[:, 0], world[:, 1], "r-", label=f"{n} x {n} grid")
    axes[0].set(title="terrain [m] (world frame)", xlabel="x [m]", ylabel="y [m]")
    axes[0].plot(*GOAL, "m*", markersize=14, label="goal")
    axes[0].legend(loc="lower left")
    fig.colorbar(t, ax=axes[0], shrink=0.8)
    panels = [
        (frame.elevation, "E [m], hatched: unobserved", "viridis"),
        (frame.normalized_elevation, "E_N [m] (Eq. 3)", "viridis"),
        (frame.attention, f"A (Eq. 7): {label}", "magma"),
        (frame.cost_scaled, "C = E_N * A, 0..100; red: lethal (> C_max)", "gray"),
    ]
    for ax, (grid, title, cmap) in zip(axes[1:], panels, strict=True):
        im = ax.imshow(grid, cmap=cmap, extent=extent)
        ax.set(title=title, xlabel="left <- y [m] -> right", ylabel="forward x [m]")
        ax.plot(0, 0, "r^", markersize=9)
        fig.colorbar(im, ax=ax, shrink=0.8)
    axes[1].contourf(
        np.flipud(~frame.observed).astype(float),
        levels=[0.5, 1.5],
        hatches=["//"],
        colors="none",
        extent=extent,
        origin="lower",
    )
    lethal = np.ma.masked_where(~frame.lethal, np.ones_like(frame.cost_scaled))
    axes[4].imshow(lethal, cmap=ListedColormap(["red"]), extent=extent)
    axes[4].plot(*to_robot_frame(waypoint["candidates"], n), "c.", markersize=5, label="arc A1")
    axes[4].plot(*to_robot_frame(waypoint["path"], n), "g-", linewidth=2, label="least-cost path")
    axes[4].plot(*to_robot_frame([waypoint["waypoint"]], n), "g*", markersize=14, label="waypoint")
    axes[4].legend(loc="lower left", fontsize=8)

    fig.suptitle("TERP cost-map chain on a synthetic terrain (robot at the red triangle)")
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/demo"), help="output folder")
    parser.add_argument("--attention-model", default=None, help="TorchScript file or 'uniform'")
    parser.add_argument("--seed", type=int, default=0, help="terrain and noise seed")
    args = parser.parse_args(argv)
    metrics = run(args.out, args.attention_model, args.seed)
    for key, value in metrics.items():
        print(f"{key}: {value}")


if __name__ == "__main__":
    main()
