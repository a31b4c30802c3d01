"""The cost-map core through the bindings: golden files, numpy oracles and input errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from terp_training import core
from terp_training.export.tolerance import terrain_chain_atols

N = 40
RES = 0.5
PAPER = core.paper_cost_params()  # the golden files' scaling: without the project's additions


@pytest.mark.golden
def test_whole_chain_matches_the_golden_files(fixtures, golden, terrain_atol, golden_atol):
    costmap = core.TerrainCostmap(
        {**PAPER, "attention_model": str(fixtures / "attention_fixture.pt")}
    )
    frame = costmap.compute_from_elevation(golden("terrain_elevation"))
    tol = terrain_atol
    np.testing.assert_allclose(
        frame.normalized_elevation,
        golden("terrain_normalized_elevation"),
        rtol=0,
        atol=tol["normalized_elevation"],
    )
    np.testing.assert_allclose(
        frame.gradient, golden("terrain_gradient"), rtol=0, atol=tol["gradient"]
    )
    np.testing.assert_allclose(
        frame.heading_gradient, golden("terrain_heading_gradient"), rtol=0, atol=tol["gradient"]
    )
    np.testing.assert_allclose(
        frame.attention,
        golden("attention_fixture.golden_output"),
        rtol=0,
        atol=golden_atol(fixtures / "attention_fixture"),
    )
    scaled = golden("terrain_cost_scaled")
    np.testing.assert_allclose(frame.cost_scaled, scaled, rtol=0, atol=tol["cost_scaled"])
    # Lethal cells compare exactly only while no golden value lies within the tolerance of C_max.
    assert np.abs(scaled - 80.0).min() > tol["cost_scaled"]
    values = golden("terrain_costmap_values")
    assert frame.costmap_values.dtype == np.uint8
    np.testing.assert_array_equal(frame.costmap_values == 254, values == 254)
    assert np.abs(frame.costmap_values.astype(int) - values).max() <= 1  # rounding ties only
    assert frame.observed.all() and frame.lethal.sum() == (values == 254).sum()


@pytest.mark.golden
def test_single_operations_match_the_golden_files(golden, terrain_atol):
    tol = terrain_atol
    e = golden("terrain_elevation")
    e_n = core.normalized_elevation(e, 0.13)
    np.testing.assert_allclose(
        e_n, golden("terrain_normalized_elevation"), rtol=0, atol=tol["normalized_elevation"]
    )
    g = core.elevation_gradient(e.astype(np.float64), RES)  # float64 input is accepted
    np.testing.assert_allclose(g, golden("terrain_gradient"), rtol=0, atol=tol["gradient"])
    np.testing.assert_allclose(
        core.heading_gradient_vector(g),
        golden("terrain_heading_gradient"),
        rtol=0,
        atol=tol["gradient"],
    )
    cost = core.compute_cost_map(
        e_n, golden("attention_fixture.golden_output"), {**PAPER, "c_max": 80.0}
    )
    np.testing.assert_allclose(
        cost["scaled"], golden("terrain_cost_scaled"), rtol=0, atol=tol["cost_scaled"]
    )


def test_terrain_tolerances_are_the_derived_ones(
    fixtures, golden, terrain_atol, golden_atol, cell_moved
):
    """terrain_tolerances.json is what terrain_chain_atols gives for the committed grids, and
    a moved cell or a changed pre-processing falls outside it."""
    e_n = golden("terrain_normalized_elevation")
    expected = terrain_chain_atols(
        golden("terrain_elevation"),
        e_n,
        golden("terrain_gradient"),
        golden("attention_fixture.golden_output"),
        golden_atol(fixtures / "attention_fixture"),
        RES,
    )
    assert terrain_atol == pytest.approx(expected, rel=1e-12)
    e = golden("terrain_elevation")
    gap = np.abs(core.normalized_elevation(cell_moved(e), 0.13) - e_n).max()
    assert gap > terrain_atol["normalized_elevation"]
    gap = np.abs(core.normalized_elevation(e, 0.14) - e_n).max()  # the clearance 1 cm off
    assert gap > terrain_atol["normalized_elevation"]
    cost = core.compute_cost_map(
        e_n, golden("attention_fixture.golden_output"), {**PAPER, "c_max": 80.0}
    )
    authors = core.compute_cost_map(
        e_n,
        golden("attention_fixture.golden_output"),
        {**PAPER, "c_max": 80.0, "cost_form": "authors"},
    )
    assert np.abs(authors["scaled"] - cost["scaled"]).max() > terrain_atol["cost_scaled"]


def test_slope_weight_adds_the_gradient_and_needs_it():
    e_n = np.zeros((4, 4), dtype=np.float32)
    e_n[0, 0] = 0.5  # high, flat
    g = np.zeros((4, 4), dtype=np.float32)
    g[0, 1] = 1.0  # low, 45 deg
    a = np.ones((4, 4), dtype=np.float32)
    cost = core.compute_cost_map(e_n, a, {"slope_weight": 0.25}, gradient=g)
    assert cost["raw"][0, 1] == pytest.approx(0.25)
    assert cost["raw"][0, 0] == pytest.approx(0.5)
    assert core.compute_cost_map(e_n, a, PAPER)["raw"][0, 1] == 0.0
    with pytest.raises(ValueError, match="needs the gradient"):
        core.compute_cost_map(e_n, a, {"slope_weight": 0.25})
    with pytest.raises(ValueError, match="needs the gradient"):
        core.compute_cost_map(e_n, a)  # the default slope_weight, TERP's, is 3


def test_heading_vector_is_the_column_ahead_nearest_first():
    g = np.arange(64, dtype=np.float32).reshape(8, 8)
    np.testing.assert_array_equal(core.heading_gradient_vector(g), [28, 20, 12, 4])


def test_gradient_matches_numpy_on_random_grids():
    rng = np.random.default_rng(0)
    e = rng.normal(size=(24, 24)).astype(np.float32)
    expected = np.hypot(*np.gradient(e.astype(np.float64), 0.25))
    np.testing.assert_allclose(core.elevation_gradient(e, 0.25), expected, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("density", [0.005, 0.05, 0.4])
def test_nearest_neighbour_fill_matches_scipy_distances(density):
    rng = np.random.default_rng(1)
    shape = (33, 41)
    observed = rng.random(shape) < density
    observed[3, 4] = True
    values = np.arange(observed.size, dtype=np.float32).reshape(shape)  # identifies the source
    filled = core.nearest_neighbour_fill(values, observed)
    source = filled.astype(int)
    rows, cols = np.divmod(source, shape[1])
    assert observed[rows, cols].all(), "every cell is filled from an observed cell"
    here_r, here_c = np.indices(shape)
    distance = np.hypot(rows - here_r, cols - here_c)
    expected = ndimage.distance_transform_edt(~observed)
    np.testing.assert_allclose(distance, expected, atol=1e-9)
    np.testing.assert_array_equal(filled[observed], values[observed])


def test_scan_points_lie_on_the_terrain():
    world = np.arange(-20.0, 20.0, 0.5)  # heights[iy, ix] at world (world[ix], world[iy])
    heights = np.add.outer(0.05 * world, 0.1 * world).astype(np.float32)  # z = 0.1 x + 0.05 y
    pts = core.simulate_scan(heights, -20.0, -20.0, 0.5, (0.0, 0.0, 0.7, 0.3), azimuth_samples=360)
    assert pts.dtype == np.float32 and pts.shape[1] == 3 and len(pts) > 2000
    inside = (np.abs(pts[:, 0]) < 19) & (np.abs(pts[:, 1]) < 19)
    expected = 0.1 * pts[inside, 0] + 0.05 * pts[inside, 1]
    np.testing.assert_allclose(pts[inside, 2], expected, atol=2e-3)
    again = core.simulate_scan(
        heights, -20.0, -20.0, 0.5, (0.0, 0.0, 0.7, 0.3), azimuth_samples=360
    )
    np.testing.assert_array_equal(pts, again)


def test_cloud_to_cost_map_marks_a_wall_lethal_and_counts_bad_points():
    heights = np.zeros((400, 400), np.float32)  # 40 m x 40 m at 0.1 m, origin (-20, -20)
    heights[:, 260:270] = 1.5  # a wall across x in [6, 7) m
    pts = core.simulate_scan(heights, -20.0, -20.0, 0.1, (0.0, 0.0, 0.6, 0.0), max_range=25.0)
    pts[:7] = np.nan
    # The paper's scaling: under TERP's defaults this wall's observed face scales to 70 of 100
    # (the slope term's maximum lies at its ends) and the step rule skips it, since the cell in
    # front of the face is unobserved (noted on issue 34).
    costmap = core.TerrainCostmap(PAPER)
    stats = costmap.add_cloud(pts, (0.0, 0.0, 0.0, 0.0))
    assert stats["non_finite"] == 7
    assert stats["input_points"] == len(pts)
    frame = costmap.compute((0.0, 0.0, 0.0, 0.0))
    wall_row = N // 2 - 12  # forward 6 m = 12 cells ahead
    assert frame.lethal[wall_row, N // 2]
    assert frame.costmap_values[wall_row, N // 2] == 254
    assert not frame.lethal[N // 2 + 4, :].any(), "flat ground behind the robot is not lethal"
    assert set(frame.timings) >= {"filter_ms", "insert_ms", "attention_ms", "total_ms"}


def test_a_stamp_lets_the_map_forget_where_a_walking_cylinder_was():
    # A cylinder (0.3 m, 1 m high) walks across 5 m ahead at 0.5 m/s; the clouds come at 10 Hz.
    # With their stamps its trail leaves the map; without them its lowest voxels stay, steps.
    xs = np.arange(400) * 0.1 - 20.0
    gx, gy = np.meshgrid(xs, xs)
    pose = (0.0, 0.0, 0.0, 0.0)

    def run(stamped):
        costmap = core.TerrainCostmap()
        moving = 0
        for k in range(60):
            cy = -3.0 + 0.05 * k
            heights = np.where(np.hypot(gx - 5.0, gy - cy) < 0.3, 1.0, 0.0).astype(np.float32)
            pts = core.simulate_scan(
                heights,
                -20.0,
                -20.0,
                0.1,
                (0.0, 0.0, 0.6, 0.0),
                azimuth_samples=900,
                max_range=12.0,
            )
            stats = costmap.add_cloud(
                pts, pose, sensor=(0.0, 0.0, 0.6), stamp=0.1 * k if stamped else None
            )
            moving = max(moving, stats["moving_tracks"])
        frame = costmap.compute(pose)
        # Cells of the cylinder's rows 2-3 m behind it (now at y = -0.05), beyond the 1.5 m the
        # step rule marks around any obstacle.
        behind = [N // 2 + 6, N // 2 + 5]  # y = -3.0 and -2.5 m
        rows = [N // 2 - 9, N // 2 - 10, N // 2 - 11]
        return moving, frame.lethal[np.ix_(rows, behind)].sum()

    moving, trail = run(stamped=True)
    assert moving == 1 and trail == 0
    moving, trail = run(stamped=False)
    assert moving == 0 and trail > 0


def test_a_sensor_frame_cloud_is_placed_by_the_sensor_pose_in_double():
    # A scan in the sensor's frame, from a sensor turned 90 deg about z at (3, -2, 0.6): the
    # same frame as the world-frame cloud rounded once, clearing from the sensor included.
    heights = np.zeros((400, 400), np.float32)
    heights[:, 260:270] = 1.5
    world = core.simulate_scan(
        heights, -20.0, -20.0, 0.1, (3.0, -2.0, 0.6, math.pi / 2), max_range=25.0
    )
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    position = np.array([3.0, -2.0, 0.6])
    local = ((world.astype(np.float64) - position) @ rot).astype(np.float32)
    local[:3] = np.nan
    pose = (3.0, -2.0, 0.0, math.pi / 2)
    a, b = core.TerrainCostmap(), core.TerrainCostmap()
    stats = a.add_sensor_cloud(local, position, rot, pose)
    assert stats["non_finite"] == 3 and stats["input_points"] == len(local)
    expected = (local.astype(np.float64) @ rot.T + position).astype(np.float32)
    b.add_cloud(expected, pose, sensor=tuple(position))
    fa, fb = a.compute(pose), b.compute(pose)
    assert fa.lethal.any(), "the wall is in the map"
    np.testing.assert_array_equal(fa.elevation, fb.elevation)
    np.testing.assert_array_equal(fa.observed, fb.observed)
    with pytest.raises(ValueError, match="not a rotation matrix"):
        a.add_sensor_cloud(local, position, 2 * rot, pose)
    with pytest.raises(ValueError, match=r"position must have shape \(3,\)"):
        a.add_sensor_cloud(local, position[:2], rot, pose)


def test_empty_cloud_gives_an_unobserved_flat_map():
    costmap = core.TerrainCostmap({"unknown_cells": "no_information"})
    costmap.add_cloud(np.zeros((0, 3), np.float32), (0.0, 0.0, 0.0, 0.0))
    frame = costmap.compute((0.0, 0.0, 0.0, 0.0))
    assert not frame.observed.any()
    assert (frame.costmap_values == 255).all()
    assert not frame.lethal.any()


def test_points_forgotten_at_once_do_not_stall_the_next_frame():
    # A random sequence found this (about 60 s in extract before the fix): the first cloud lies
    # beyond keep_radius from the robot, is forgotten at once, and a point at the origin (what
    # many LiDAR drivers send for a missing return) follows. The map holds that one voxel.
    cm = core.TerrainCostmap({})
    pts = np.array([[0.001, 0.002, 0.003], [0.0, 0.001, 0.0], [0.002, 0.0, 0.001]], np.float32)
    cm.add_cloud(pts, (-5.8, 40.0, 0.57, -6.26))
    assert cm.compute((-2.66, 1.78, -0.06, -5.52)).work["leaves_visited"] == 0
    cm.add_cloud(np.zeros((1, 3), np.float32), (0.63, 0.18, 0.10, -1.85))
    frame = cm.compute((0.99, -4.71, -0.04, -1.04))
    assert frame.work["leaves_visited"] <= 1 and frame.work["merged_leaves"] == 0
    assert 0 < frame.work["columns_read"] <= cm.window_columns**2
    assert cm.num_octree_leaves == 1
    assert frame.observed.sum() == 1
    assert np.isfinite(frame.cost_scaled).all()


@pytest.mark.parametrize(
    ("points", "error", "message"),
    [
        (np.zeros((5, 2), np.float32), ValueError, r"shape \(N, 3\), got \(5, 2\)"),
        (np.zeros((5, 3), np.int64), TypeError, "float32 or float64 array, got dtype int64"),
        (np.zeros(3, np.float32), ValueError, r"shape \(N, 3\), got \(3,\)"),
    ],
)
def test_bad_point_arrays_raise_clear_errors(points, error, message):
    with pytest.raises(error, match=message):
        core.TerrainCostmap().add_cloud(points, (0.0, 0.0, 0.0, 0.0))


def test_bad_grids_and_poses_raise_clear_errors():
    with pytest.raises(ValueError, match=r"n x n array, got shape \(4, 5\)"):
        core.normalized_elevation(np.zeros((4, 5), np.float32), 0.13)
    with pytest.raises(TypeError, match="got dtype int32"):
        core.elevation_gradient(np.zeros((4, 4), np.int32), 0.5)
    with pytest.raises(TypeError, match="observed must be a bool array"):
        core.nearest_neighbour_fill(np.zeros((4, 4), np.float32), np.zeros((4, 4)))
    with pytest.raises(ValueError, match=r"observed must have shape \(4, 4\)"):
        core.nearest_neighbour_fill(np.zeros((4, 4), np.float32), np.zeros((3, 4), bool))
    with pytest.raises(ValueError, match=r"pose must be \(x, y, z, yaw\)"):
        core.TerrainCostmap().compute((0.0, 0.0))
    with pytest.raises(ValueError, match="not finite"):
        core.TerrainCostmap().compute((float("nan"), 0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"elevation must be a 2-D n x n array"):
        core.TerrainCostmap().compute_from_elevation(np.zeros((40,), np.float32))


def test_parameters_are_validated_by_name():
    with pytest.raises(core.ParameterError, match="unknown parameter 'grid_sise'"):
        core.TerrainCostmap({"grid_sise": 40})
    with pytest.raises(ValueError, match=r"'c_max' = 120 is out of range \[0, 100\]"):
        core.TerrainCostmap({"c_max": 120.0})
    with pytest.raises(ValueError, match="'grid_size' = 41: must be even"):
        core.TerrainCostmap({"grid_size": 41})
    params = core.TerrainCostmap({"grid_size": 20, "ground_clearance": 0.2}).params
    assert params["grid_size"] == 20 and params["ground_clearance"] == 0.2


def test_param_fields_document_every_default():
    fields = {f["name"]: f for f in core.param_fields()}
    assert core.default_params() == core.TerrainCostmap().params
    assert fields["resolution"]["unit"] == "m/cell" and fields["resolution"]["default"] == 0.5
    assert fields["ground_clearance"]["default"] == pytest.approx(0.13)
    assert all(f["doc"] for f in fields.values())


def test_model_file_errors_name_the_file_and_the_shapes(tmp_path, fixtures):
    if not core.torchscript_supported():
        pytest.fail("this build has no libtorch, but the project requires it")
    missing = tmp_path / "missing.pt"
    with pytest.raises(core.ModelLoadError, match=r"missing\.pt' does not exist.*\(1, 1, 40, 40\)"):
        core.TerrainCostmap({"attention_model": str(missing)})
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"\x00not a zip archive")
    with pytest.raises(core.ModelLoadError, match=r"corrupt\.pt' is not a loadable TorchScript"):
        core.TerrainCostmap({"attention_model": str(corrupt)})
    with pytest.raises(
        core.ModelLoadError, match=r"returned shape \[1, 8, 40, 40\].*\(1, 40, 40\)"
    ):
        core.TerrainCostmap({"attention_model": str(fixtures / "wrong_shape_model.pt")})


def test_resample_to_world_is_the_identity_on_a_matching_grid():
    values = np.random.default_rng(3).integers(0, 253, size=(N, N), dtype=np.uint8)
    window = core.resample_to_world(values, RES, (0.0, 0.0, 0.0, 0.0), -9.75, -9.75, RES)
    assert window["index_bounds"] == (0, 0, N, N)
    # data[iy, ix] is world (x, y); heading row = 39 - ix (forward = x), column = 39 - iy (left = y)
    np.testing.assert_array_equal(window["data"], values[::-1, ::-1].T)
    with pytest.raises(TypeError, match="uint8"):
        core.resample_to_world(values.astype(np.int32), RES, (0, 0, 0, 0), 0.0, 0.0, RES)
