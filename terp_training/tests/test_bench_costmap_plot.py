"""The cost-map benchmark's figures and drive summary (terp_training.bench.costmap_plot)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from terp_training.bench import costmap_plot as plot


def write_inputs(tmp_path, frames: int = 250):
    stages = {key: 0.1 for key, _ in plot.CHAIN_STAGES} | {"total": 0.8, "mapping": 0.4}
    chain = [
        {"n": n, "resolution": r, "clearing": c, "median_ms": stages}
        for n, r in ((40, 0.5), (160, 0.125))
        for c in (True, False)
    ]
    reference = {"median_ms": {key: 5.0 for key, _ in plot.REFERENCE_STAGES} | {"mapping": 15.0}}
    (tmp_path / "bench.json").write_text(json.dumps({"chain": chain, "reference": reference}))
    lines = [
        "frame,x,y,points,filter_ms,insert_ms,clear_ms,extract_ms,attention_ms,total_ms,"
        "octree_leaves"
    ]
    for k in range(frames):
        total = 2.0 + 0.001 * k  # 1 ms more per 1000 frames
        leaves = min(1000 + 10 * k, 2000)  # grows, then bounded
        lines.append(f"{k},{0.4 * k},0,26000,0.5,0.6,1.0,0.1,0.3,{total},{leaves}")
    (tmp_path / "drive.csv").write_text("\n".join(lines) + "\n")


def test_figures_and_drive_summary(tmp_path, capsys):
    write_inputs(tmp_path)
    plot.main(
        [
            "--json",
            str(tmp_path / "bench.json"),
            "--drive",
            str(tmp_path / "drive.csv"),
            "--out",
            str(tmp_path / "figs"),
        ]
    )
    for name in ("bench_costmap_stages.png", "bench_costmap_drive.png"):
        assert (tmp_path / "figs" / name).stat().st_size > 10_000
    summary = json.loads((tmp_path / "figs" / "bench_costmap_drive_summary.json").read_text())
    assert summary["frames"] == 250
    assert summary["total_ms_slope_per_1000_frames"] == pytest.approx(1.0, abs=1e-6)
    assert summary["octree_leaves_second_half"] == [2000, 2000]
    assert len(summary["median_total_ms_per_100_frames"]) == 3
    assert summary == json.loads(capsys.readouterr().out)


def test_an_empty_drive_is_refused(tmp_path):
    (tmp_path / "drive.csv").write_text("frame,total_ms\n")
    with pytest.raises(ValueError, match="no frames"):
        plot.read_drive(tmp_path / "drive.csv")


def test_running_summary_of_a_flat_drive_has_no_slope():
    frames = np.arange(300.0)
    drive = {"frame": frames, "total_ms": np.full(300, 1.5), "octree_leaves": np.full(300, 7.0)}
    summary = plot.drive_summary(drive)
    assert summary["total_ms_slope_per_1000_frames"] == pytest.approx(0.0, abs=1e-9)
    assert summary["median_total_ms_per_100_frames"] == [1.5, 1.5, 1.5]
