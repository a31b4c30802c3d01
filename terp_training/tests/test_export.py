"""Export is a tested contract: the TorchScript file, its golden pair, and the C++ side agree."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from terp_training import core
from terp_training.export import export_attention_mask, load_torchscript
from terp_training.export.tolerance import module_atol
from terp_training.gridio import load_grid
from terp_training.models import AttentionMask, MapAttentionBranch


@pytest.mark.golden
def test_committed_fixture_reproduces_its_golden_pair(fixtures, golden_atol):
    module = load_torchscript(fixtures / "attention_fixture.pt")
    e_n = load_grid(fixtures / "attention_fixture.golden_input.txt")
    with torch.inference_mode():
        a = module(torch.from_numpy(e_n)[None, None])[0].numpy()
    expected = load_grid(fixtures / "attention_fixture.golden_output.txt")
    atol = golden_atol(fixtures / "attention_fixture")
    assert atol == pytest.approx(module_atol(module, expected, e_n.size), rel=1e-6)
    np.testing.assert_allclose(a, expected, rtol=0, atol=atol)


@pytest.mark.golden
def test_export_round_trip_in_python_and_in_cpp(tmp_path, golden, golden_atol):
    torch.manual_seed(5)
    branch = MapAttentionBranch()
    e_n = golden("terrain_normalized_elevation")
    path = export_attention_mask(AttentionMask(branch), tmp_path / "mask.pt", e_n, {"run": "test"})
    meta = json.loads((tmp_path / "mask.json").read_text())
    assert meta["input_shape"] == [1, 1, 40, 40] and meta["output_shape"] == [1, 40, 40]
    assert meta["run"] == "test"
    expected = load_grid(tmp_path / "mask.golden_output.txt")
    np.testing.assert_array_equal(load_grid(tmp_path / "mask.golden_input.txt"), e_n)
    with torch.inference_mode():
        direct = AttentionMask(branch).eval()(torch.from_numpy(e_n)[None, None])[0].numpy()
    atol = golden_atol(tmp_path / "mask")
    assert atol == pytest.approx(module_atol(load_torchscript(path), expected, e_n.size), rel=1e-6)
    np.testing.assert_allclose(direct, expected, rtol=0, atol=atol)
    # The C++ core loads the same file through libtorch and gives the same mask.
    costmap = core.TerrainCostmap({"attention_model": str(path)})
    frame = costmap.compute_from_elevation(golden("terrain_elevation"))
    np.testing.assert_allclose(frame.attention, expected, rtol=0, atol=atol)
    assert "mask.pt" in costmap.attention_description


def test_attention_mask_is_the_channel_sum_of_f_ref():
    torch.manual_seed(0)
    branch = MapAttentionBranch().eval()
    x = torch.randn(2, 1, 16, 16)
    with torch.inference_mode():
        f_ref = branch(x)
        a = AttentionMask(branch)(x)
    assert f_ref.shape == (2, 8, 16, 16) and (f_ref >= 0).all()
    torch.testing.assert_close(a, f_ref.sum(dim=1))


def test_recard_replaces_only_the_evaluation_section_and_pairs_by_episode():
    from terp_training.export.card import paired_lines
    from terp_training.export.recard import SECTION, replace_section

    card = f"# card\n\n## Training\n\nkept\n\n{SECTION}\n\nold table\n\n## Assessment\n\nkept too\n"
    new = replace_section(card, [SECTION, "", "new table", ""])
    assert "old table" not in new and "new table" in new
    assert new.startswith("# card\n\n## Training\n\nkept\n") and new.endswith("kept too\n")
    rows = {
        "a": [{"seed": s, "outcome": o} for s, o in enumerate(["collision", "success", "success"])],
        "b": [{"seed": s, "outcome": o} for s, o in enumerate(["collision", "collision", "stuck"])],
    }
    collision, success = paired_lines(rows, "a", "b")
    assert "1 against 2; only a: 0, only b: 1, both: 1" in collision
    assert "2 against 0; only a: 2, only b: 0, both: 0" in success


def test_attention_report_compares_lethal_cells_and_costs_with_the_uniform_mask(fixtures, golden):
    """The report's lethal IoU and cost change against the uniform mask: 1 and 0 for a model
    that is the uniform mask, the set overlap of the frames' lethal cells otherwise."""
    from terp_training.export.attention_report import compare

    maps = [{"E": golden("terrain_elevation"), "observed": np.ones((40, 40), bool)}]
    maps[0] |= {"family": "high", "seed": 0, "step": 0}
    models = {"uniform": "uniform", "same": "uniform"}
    models["fixture"] = str(fixtures / "attention_fixture.pt")
    stats, frames = compare(maps, models, {"c_max": 80.0})
    row, f = stats[0], frames[0]
    assert row["same_lethal_iou_vs_uniform"] == 1.0
    assert row["same_cost_change_vs_uniform"] == 0.0
    uniform, fixture = f["uniform"].lethal, f["fixture"].lethal
    both, either = (uniform & fixture).sum(), (uniform | fixture).sum()
    assert 0 < both < either  # the fixture keeps some lethal cells and changes others
    assert row["fixture_lethal_iou_vs_uniform"] == pytest.approx(both / either)
    change = np.abs(f["fixture"].cost_scaled - f["uniform"].cost_scaled).mean()
    assert row["fixture_cost_change_vs_uniform"] == pytest.approx(change) and change > 1.0
