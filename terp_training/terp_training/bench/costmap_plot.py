"""Figures of ``bench_costmap`` (``make benchmark``): where a cost-map frame's time goes, for the
chain and for the reference way of building the map, and the stage times over the long drive.

    python -m terp_training.bench.costmap_plot --json out/bench_costmap.json \
        --drive out/bench_costmap_drive.csv --out out

writes ``bench_costmap_stages.png`` and ``bench_costmap_drive.png`` and prints the drive's
summary (medians per 100 frames, the fitted slope of the frame time and of the stored voxels).
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

CHAIN_STAGES = (
    ("voxel_filter", "voxel filter"),
    ("octomap_insert", "OctoMap insert"),
    ("clearing", "clearing rays"),
    ("grid_extract", "grid extract"),
    ("nn_fill", "NN fill"),
    ("features", "E_N, G, h"),
    ("attention", "attention"),
    ("cost", "cost"),
)
REFERENCE_STAGES = (
    ("pcl_voxel_grid", "voxel filter"),
    ("octomap_insert_point_cloud", "OctoMap insert"),
    ("leaf_walk", "grid extract"),
)
MAPPING_STAGES = ("voxel filter", "OctoMap insert", "clearing rays", "grid extract")
DRIVE_COLUMNS = ("filter_ms", "insert_ms", "clear_ms", "extract_ms", "attention_ms", "total_ms")


def read_drive(path: Path) -> dict[str, np.ndarray]:
    """The drive CSV as columns of floats."""
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no frames")
    return {key: np.array([float(r[key]) for r in rows]) for key in rows[0]}


def drive_summary(drive: dict[str, np.ndarray]) -> dict:
    """Medians per block of 100 frames, and least-squares slopes over the whole drive."""
    frames = drive["frame"]
    blocks = [
        round(float(np.median(drive["total_ms"][i : i + 100])), 3)
        for i in range(0, len(frames), 100)
    ]
    slope_ms = float(np.polyfit(frames, drive["total_ms"], 1)[0])
    slope_leaves = float(np.polyfit(frames, drive["octree_leaves"], 1)[0])
    half = len(frames) // 2
    return {
        "frames": len(frames),
        "median_total_ms_per_100_frames": blocks,
        "total_ms_slope_per_1000_frames": round(1000 * slope_ms, 4),
        "octree_leaves_slope_per_1000_frames": round(1000 * slope_leaves, 1),
        "octree_leaves_second_half": [
            int(drive["octree_leaves"][half:].min()),
            int(drive["octree_leaves"][half:].max()),
        ],
        "median_total_ms": round(float(np.median(drive["total_ms"])), 3),
        "max_total_ms": round(float(drive["total_ms"].max()), 3),
    }


def plot_stages(bench: dict, path: Path) -> None:
    """Stacked bars of the median stage times: the chain at each n, with and without clearing;
    and the stages that build the map, the chain's against the reference's, at n = 40."""
    # (label, stages, the median of the whole: a sum of medians is not the median of the sum)
    rows = []
    for run in bench["chain"]:
        label = f"n = {run['n']} ({run['resolution']} m){', clearing' if run['clearing'] else ''}"
        stages = [(name, run["median_ms"][key]) for key, name in CHAIN_STAGES]
        rows.append((label, stages, run["median_ms"]["total"]))
    ref = bench["reference"]
    mapping = [
        (
            "reference: PCL + insertPointCloud + leaf walk",
            [(name, ref["median_ms"][key]) for key, name in REFERENCE_STAGES],
            ref["median_ms"]["mapping"],
        ),
        (
            "the chain, n = 40, clearing",
            [(name, value) for name, value in rows[0][1] if name in MAPPING_STAGES],
            bench["chain"][0]["median_ms"]["mapping"],
        ),
    ]
    names = [name for _, name in CHAIN_STAGES]
    colours = dict(zip(names, plt.get_cmap("tab10").colors, strict=False))
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5), gridspec_kw={"width_ratios": [3, 2]})
    for ax, subset, title in (
        (axes[0], rows, "the chain (ms per frame: stage medians; label: median total)"),
        (axes[1], mapping, "building the map, n = 40 (ms per frame)"),
    ):
        for y, (_, stages, total) in enumerate(subset):
            left = 0.0
            for name, value in stages:
                ax.barh(y, value, left=left, color=colours[name], label=name if y == 0 else None)
                left += value
            ax.text(left, y, f" {total:.2f}", va="center", fontsize=8)
        ax.set_yticks(range(len(subset)), [label for label, _, _ in subset], fontsize=8)
        ax.invert_yaxis()
        ax.set_title(title, fontsize=10)
    handles = [plt.Rectangle((0, 0), 1, 1, color=colours[n]) for n in names]
    fig.legend(handles, names, loc="lower center", ncol=len(names), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_drive(drive: dict[str, np.ndarray], path: Path) -> None:
    """Stage times per frame (thin) with their 25-frame running medians, and stored voxels."""
    frames = drive["frame"]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    for key in DRIVE_COLUMNS:
        values = drive[key]
        (line,) = top.plot(frames, values, lw=0.4, alpha=0.35)
        running = np.array([np.median(values[max(0, i - 12) : i + 13]) for i in range(len(values))])
        top.plot(frames, running, lw=1.4, color=line.get_color(), label=key.removesuffix("_ms"))
    top.set_ylabel("ms per frame")
    top.set_ylim(0, float(np.percentile(drive["total_ms"], 99.5)) * 1.2)
    top.legend(ncol=6, fontsize=8, loc="upper right")
    top.set_title("cost-map stages over the drive (n = 40, clearing on; one scan per 0.4 m)")
    bottom.plot(frames, drive["octree_leaves"] / 1000.0, color="k")
    bottom.set_ylabel("OctoMap leaves [thousands]")
    bottom.set_xlabel("frame")
    bottom.set_ylim(0, None)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, required=True, help="bench_costmap's output")
    parser.add_argument("--drive", type=Path, help="bench_costmap's drive CSV")
    parser.add_argument("--out", type=Path, required=True, help="folder for the figures")
    args = parser.parse_args(argv)
    bench = json.loads(args.json.read_text(encoding="utf-8"))
    args.out.mkdir(parents=True, exist_ok=True)
    plot_stages(bench, args.out / "bench_costmap_stages.png")
    if args.drive:
        drive = read_drive(args.drive)
        plot_drive(drive, args.out / "bench_costmap_drive.png")
        summary = drive_summary(drive)
        (args.out / "bench_costmap_drive_summary.json").write_text(
            json.dumps(summary, indent=1) + "\n", encoding="utf-8"
        )
        print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
