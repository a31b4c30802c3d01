"""The tilt-supervised attention (train.tilt_attention, export.tilt_attention): its target, its
loss and score, and a tiny run trained, exported and reloaded."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch

from terp_training.export.cli import main as export_main
from terp_training.export.torchscript import load_torchscript
from terp_training.gridio import load_grid
from terp_training.sim.terrain import Terrain
from terp_training.train import cli
from terp_training.train.tilt_attention import (
    TiltAttentionParams,
    TiltRunError,
    draw_maps,
    hazard_share,
    mask_loss,
    scores,
    train,
)

RES = 0.1  # [m] between the test terrains' samples


def plane(slope_deg: float, size: float = 12.0) -> Terrain:
    """A plane rising along world x at `slope_deg`, centred on the origin."""
    n = round(size / RES) + 1
    x = (np.arange(n) - n // 2) * RES
    heights = np.tile(math.tan(math.radians(slope_deg)) * x, (n, 1))
    return Terrain(heights, RES, (-(n // 2) * RES, -(n // 2) * RES))


def centres(k: int, spacing: float = 0.5) -> np.ndarray:
    """A k x k grid of cell centres [m] around the origin, (k, k, 2)."""
    axis = (np.arange(k) - k // 2) * spacing
    return np.stack(np.meshgrid(axis, axis), axis=-1)


@pytest.mark.parametrize(
    ("slope", "expected"),
    [(0.0, 0.0), (20.0, 0.0), (40.0, 1.0)],
)
def test_a_plane_is_beyond_the_limits_in_every_orientation_or_in_none(slope, expected):
    # 40 deg: pitch or roll above 30 deg whatever the heading (at 45 deg atan(tan 40 cos 45)
    # = 30.6 deg); 20 deg: within it in every heading.
    share = hazard_share(plane(slope), centres(6), headings=4)
    assert np.all(share == expected)


def test_a_wall_under_the_body_is_beyond_the_limits_near_it_only():
    flat = plane(0.0)
    heights = flat.heights.copy()
    n = heights.shape[0]
    heights[:, n // 2 : n // 2 + 2] += 0.3  # a 0.2 m wide, 0.3 m high wall along y at x = 0
    share = hazard_share(Terrain(heights, RES, flat.origin), centres(10), headings=4)
    x = centres(10)[..., 0]
    assert np.all(share[np.abs(x) <= 0.5] > 0)  # the chassis over the wall, any heading
    assert np.all(share[np.abs(x) >= 1.5] == 0)  # the whole body beside it


def test_cells_off_the_terrain_have_no_share():
    share = hazard_share(plane(0.0, size=4.0), centres(10), headings=2)  # 5 m > the terrain
    assert np.isnan(share).any() and np.isfinite(share).any()
    assert np.all(np.isnan(share[0, :]))  # 2.5 m out: the robot stands off the terrain


def test_mask_loss_is_the_squared_error_to_the_target_over_known_cells():
    share = torch.tensor([[0.0, 0.5], [float("nan"), 1.0]])
    predicted = torch.tensor([[1.0, 1.0], [123.0, 4.0]])
    # targets 1, 2.5, (unknown), 4 -> errors 0, 2.25, 0 over three cells
    assert float(mask_loss(predicted, share, gain=3.0)) == pytest.approx(0.75)


def test_scores_rank_masks_by_how_they_separate_the_cells():
    share = np.array([[0.0, 0.0, 0.25, 1.0, np.nan]])
    assert scores(share + 1.0, share)["auroc"] == pytest.approx(1.0)
    assert scores(1.0 - share, share)["auroc"] == pytest.approx(0.0)
    uniform = scores(np.ones_like(share), share)
    assert uniform["auroc"] == pytest.approx(0.5)
    assert uniform["hazard_cells"] == pytest.approx(0.5)  # 2 of the 4 known cells


def test_drawn_maps_are_seeded_and_hold_hazards():
    params = TiltAttentionParams(poses_per_terrain=2)
    a, b = draw_maps(8, params, seed=5, progress=False), draw_maps(8, params, 5, progress=False)
    np.testing.assert_array_equal(a.normalized_elevation, b.normalized_elevation)
    np.testing.assert_array_equal(a.share, b.share)
    assert a.families == ("low", "low", "medium", "medium", "high", "high", "curb", "curb")
    assert np.nanmax(a.share) == 1.0 and np.nanmin(a.share) == 0.0


TINY = "maps = 24\nheldout_maps = 8\nepochs = 3\nposes_per_terrain = 4\nseed = 2\n"


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("tilt")
    (root / "tiny.toml").write_text(TINY)
    run = root / "run"
    status = cli.main(["tilt-attention", "--config", str(root / "tiny.toml"), "--run", str(run)])
    assert status == 0
    return run


def test_tiny_run_learns_and_logs(tiny_run):
    log = (tiny_run / "log.csv").read_text().splitlines()
    assert log[0] == "epoch,train_loss,heldout_loss" and len(log) == 4
    losses = [float(line.split(",")[1]) for line in log[1:]]
    assert all(math.isfinite(v) for v in losses) and losses[-1] < losses[0]
    summary = json.loads((tiny_run / "summary.json").read_text())
    assert 0.0 <= summary["heldout"]["auroc"] <= 1.0
    config = json.loads((tiny_run / "config.json").read_text())
    assert config["maps"] == 24 and config["hazard_gain"] == TiltAttentionParams().hazard_gain


def test_a_run_folder_is_not_trained_into_twice(tiny_run):
    with pytest.raises(TiltRunError, match="already holds a run"):
        train(TiltAttentionParams(maps=1, heldout_maps=1, epochs=1), tiny_run, progress=False)


def test_bad_config_stops_the_run_naming_the_key(tmp_path, capsys):
    (tmp_path / "bad.toml").write_text("hazard_gian = 2.0\n")
    assert cli.main(["tilt-attention", "--config", str(tmp_path / "bad.toml")]) == 2
    assert "hazard_gian" in capsys.readouterr().err
    (tmp_path / "range.toml").write_text("headings = 0\n")
    assert cli.main(["tilt-attention", "--config", str(tmp_path / "range.toml")]) == 2
    assert "headings" in capsys.readouterr().err
    (tmp_path / "even.toml").write_text("spatial_kernel = 4\n")
    assert cli.main(["tilt-attention", "--config", str(tmp_path / "even.toml")]) == 2
    assert "spatial_kernel must be odd" in capsys.readouterr().err


def test_export_reproduces_its_golden_pair_and_writes_the_card(tiny_run, tmp_path, golden_atol):
    assert export_main(["tilt-attention", "--run", str(tiny_run), "--out", str(tmp_path)]) == 0
    stem = tmp_path / "attention_tilt"
    module = load_torchscript(f"{stem}.pt")
    e_n = load_grid(f"{stem}.golden_input.txt")
    with torch.inference_mode():
        output = module(torch.from_numpy(e_n[None, None].astype(np.float32))).numpy()[0]
    golden = load_grid(f"{stem}.golden_output.txt")
    np.testing.assert_allclose(output, golden, atol=golden_atol(stem))
    meta = json.loads((tmp_path / "attention_tilt.json").read_text())
    assert meta["grid_size"] == 40 and meta["config"]["maps"] == 24
    card = (tmp_path / "attention_tilt_card.md").read_text()
    assert "| uniform | 0.500 |" in card and "| tilt-supervised |" in card
    for name in ("attention_tilt.png", "attention_tilt_curve.png"):
        assert (tmp_path / name).stat().st_size > 0


def test_export_of_a_folder_without_a_run_is_an_error(tmp_path, capsys):
    assert export_main(["tilt-attention", "--run", str(tmp_path), "--out", str(tmp_path)]) == 2
    assert "no finished tilt-attention run" in capsys.readouterr().err
