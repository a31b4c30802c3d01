"""make demo's TERP loop, cut short: the figure and the metrics of every method are written."""

from __future__ import annotations

import json

import pytest

from terp_training import demo


def test_demo_writes_figure_and_metrics(tmp_path, capsys):
    out = tmp_path / "demo"
    demo.main(["--out", str(out), "--perception", "ground_truth", "--time-limit", "4",
               "--methods", "terp,ego_graph"])  # fmt: skip
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["family"] == "high" and metrics["seed"] == 3
    assert set(metrics["runs"]) == {"terp", "ego_graph"}
    for run in metrics["runs"].values():
        assert run["steps"] > 10 and run["ceg_m"] >= 0 and run["outcome"] != "running"
    assert (out / "drive.png").stat().st_size > 10_000
    assert "terp" in capsys.readouterr().out


def test_demo_refuses_unknown_methods(tmp_path):
    with pytest.raises(SystemExit):
        demo.main(["--out", str(tmp_path), "--methods", "terp,teleport"])
