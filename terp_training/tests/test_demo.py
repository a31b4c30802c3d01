"""make demo's TERP loop, cut short: the figure and the metrics of every method are written."""

from __future__ import annotations

import json

import numpy as np
import pytest

from terp_training import demo
from terp_training.eval.runner import SCENARIOS, Job, Settings, job_episode, run_job
from terp_training.protocol import eval_episodes
from terp_training.sim.metrics import cumulative_elevation_gradient


def test_demo_writes_figure_and_metrics(tmp_path, capsys):
    out = tmp_path / "demo"
    demo.main(["--out", str(out), "--perception", "ground_truth", "--time-limit", "4",
               "--methods", "terp,ego_graph"])  # fmt: skip
    metrics = json.loads((out / "metrics.json").read_text())
    # terp-eval's first high-elevation episode of the test block: a hazard on its line.
    assert (metrics["split"], metrics["family"], metrics["index"]) == ("test", "high", 0)
    assert metrics["seed"] == eval_episodes("test", SCENARIOS, 1)[2].seed
    assert metrics["line"]["kind"] == "hazard"
    assert set(metrics["runs"]) == {"terp", "ego_graph"}
    for run in metrics["runs"].values():
        assert run["steps"] > 10 and run["outcome"] != "running"
        assert run["ceg_m"] > 0.01  # every drive across high-elevation ground climbs
    assert (out / "drive.png").stat().st_size > 10_000
    assert "terp" in capsys.readouterr().out


def test_the_demo_episode_is_terp_evals(tmp_path):
    """The demo drives the same episode as terp-eval (terrain, task, noise): the same outcome
    and trajectory as the runner's row for it."""
    settings = Settings(perception="ground_truth", time_limit=3.0)
    job = demo.demo_job("validation", "low", 1)
    drive = demo.drive(settings, job_episode(job, settings), "dwa")
    row = run_job(Job("dwa", "low", job.seed, 1), settings)
    assert drive.metrics["start"] == row["start"] and drive.metrics["goal"] == row["goal"]
    assert drive.metrics["steps"] == row["steps"]
    assert np.allclose(drive.trajectory["x"][::5], row["trajectory"]["x"], atol=1e-3)
    ceg = cumulative_elevation_gradient(drive.trajectory["z"])
    assert drive.metrics["ceg_m"] == pytest.approx(ceg) and ceg > 0
    assert row["ceg_m"] == pytest.approx(ceg)


def test_demo_refuses_unknown_methods(tmp_path):
    with pytest.raises(SystemExit):
        demo.main(["--out", str(tmp_path), "--methods", "terp,teleport"])


def test_the_demo_draws_terps_memory_and_its_route(tmp_path):
    """In the route setting TERP's drive keeps the ground its cost-map remembers (the start and
    the trajectory observed) and the route it followed last, which ends at the goal."""
    settings = Settings(perception="ground_truth", time_limit=4.0, setting="route")
    job = demo.demo_job("validation", "medium", 0)
    drive = demo.drive(settings, job_episode(job, settings), "terp")
    w = drive.memory
    assert w is not None and w["cost"].shape == w["observed"].shape
    for x, y in ((drive.trajectory["x"][0], drive.trajectory["y"][0]),
                 (drive.trajectory["x"][-1], drive.trajectory["y"][-1])):  # fmt: skip
        row, col = w["mapping"].cell_of((x, y))
        assert w["observed"][row, col], "the ground driven over is remembered"
    assert drive.route is not None and np.allclose(drive.route[-1], drive.metrics["goal"])
    assert demo.drive(settings, job_episode(job, settings), "dwa").memory is None
    demo.draw(tmp_path / "drive.png", job_episode(job, settings).terrain, {"terp": drive},
              "ground_truth")  # fmt: skip
    assert (tmp_path / "drive.png").stat().st_size > 10_000
