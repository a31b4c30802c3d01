"""The waypoint selector through the bindings, against scipy's Dijkstra as an oracle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from terp_training import core


def scipy_grid_dijkstra(cost, lethal, source, resolution, distance_weight):
    """The same graph built independently: 8-connected, lethal cells never entered, no diagonal
    step past a lethal cell, edge = step * ((C(a) + C(b)) / 2 + distance_weight)."""
    rows, cols = cost.shape
    index = np.arange(rows * cols).reshape(rows, cols)
    src, dst, weight = [], [], []
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if dr == dc == 0:
                continue
            r0, r1 = max(0, -dr), rows - max(0, dr)
            c0, c1 = max(0, -dc), cols - max(0, dc)
            a = (slice(r0, r1), slice(c0, c1))
            b = (slice(r0 + dr, r1 + dr), slice(c0 + dc, c1 + dc))
            ok = ~lethal[b]
            if dr and dc:
                ok &= ~lethal[(slice(r0 + dr, r1 + dr), slice(c0, c1))]
                ok &= ~lethal[(slice(r0, r1), slice(c0 + dc, c1 + dc))]
            step = resolution * (np.sqrt(2.0) if dr and dc else 1.0)
            w = step * ((cost[a].astype(np.float64) + cost[b]) / 2 + distance_weight)
            src.append(index[a][ok])
            dst.append(index[b][ok])
            weight.append(w[ok])
    graph = coo_matrix(
        (np.concatenate(weight), (np.concatenate(src), np.concatenate(dst))),
        shape=(rows * cols, rows * cols),
    ).tocsr()
    out = dijkstra(graph, directed=True, indices=index[source])
    return out.reshape(rows, cols)


@pytest.mark.parametrize("seed", range(6))
def test_dijkstra_matches_scipy_on_random_cost_maps(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(10, 40))
    cost = rng.uniform(0, 100, size=(n, n)).astype(np.float32)
    lethal = rng.random((n, n)) < rng.uniform(0.0, 0.35)
    source = (n // 2, n // 2)
    lethal[source] = False
    ours = core.grid_dijkstra(cost, lethal, source, 0.5, 1.0)
    expected = scipy_grid_dijkstra(cost, lethal, source, 0.5, 1.0)
    np.testing.assert_allclose(ours, expected, rtol=1e-9)
    assert np.isinf(ours[lethal]).all()


def inflated(lethal: np.ndarray, robot: tuple[int, int], radius: float, res: float) -> np.ndarray:
    """The selector's blocked cells, written out: centres nearer than `radius` to a lethal cell's
    square, except the non-lethal ones within radius plus a cell of the robot."""
    reach = int(np.ceil(radius / res + 0.5))
    i, j = np.mgrid[-reach : reach + 1, -reach : reach + 1]
    gap = np.hypot(np.maximum(np.abs(i) - 0.5, 0), np.maximum(np.abs(j) - 0.5, 0)) * res
    blocked = ndimage.binary_dilation(lethal, structure=gap < radius)
    rows, cols = np.indices(lethal.shape)
    near = np.hypot(rows - robot[0], cols - robot[1]) * res <= radius + res
    return np.where(near, lethal, blocked)


@pytest.mark.parametrize("progress", [0.0, 5.0])
def test_waypoint_is_on_the_arc_and_its_path_is_least_cost(progress):
    rng = np.random.default_rng(7)
    cost = rng.uniform(0, 60, size=(40, 40)).astype(np.float32)
    lethal = cost > 55
    lethal[20, 20] = False
    goal = (-200.0, 35.0)
    params = {"progress_weight": progress}
    result = core.select_waypoint(cost, lethal, 0.5, (20, 20), goal, params)
    assert result["ok"] and result["status"] in {"arc", "widened_arc"}
    path = result["path"]
    assert tuple(path[0]) == (20, 20) and tuple(path[-1]) == result["waypoint"]
    assert (np.abs(np.diff(path, axis=0)) <= 1).all()
    assert not lethal[path[:, 0], path[:, 1]].any()
    # Paths keep inflation_radius (0.55 m) from lethal cells' squares.
    radius = core.default_planner_params()["inflation_radius"]
    blocked = inflated(lethal, (20, 20), radius, 0.5)
    assert not blocked[path[1:, 0], path[1:, 1]].any()
    full = scipy_grid_dijkstra(cost, blocked, (20, 20), 0.5, 1.0)
    candidates = result["candidates"]
    to_goal = np.hypot(candidates[:, 0] - goal[0], candidates[:, 1] - goal[1]) * 0.5
    score = full[candidates[:, 0], candidates[:, 1]] + progress * to_goal
    chosen = np.flatnonzero((candidates == result["waypoint"]).all(axis=1))[0]
    assert score[chosen] == pytest.approx(score.min(), rel=1e-9), "Eq. 13-14, plus the progress"
    assert result["path_cost"] == pytest.approx(full[tuple(result["waypoint"])], rel=1e-9)
    radius_cells = result["r_explore"] / 0.5
    distance = np.hypot(*(np.array(result["waypoint"]) - 20))
    assert abs(distance - radius_cells) <= 0.5 + 1e-9


def test_statuses_and_input_errors():
    flat = np.zeros((40, 40), np.float32)
    free = np.zeros((40, 40), bool)
    assert core.select_waypoint(flat, free, 0.5, (20, 20), (5.0, 30.0))["status"] == "goal"
    blocked = core.select_waypoint(flat, np.ones((40, 40), bool), 0.5, (20, 20), (-99.0, 20.0))
    assert blocked["status"] == "no_safe_waypoint" and not blocked["ok"]
    assert blocked["path"].shape == (0, 2)
    bad = core.select_waypoint(flat, free, 0.5, (20, 20), (float("nan"), 0.0))
    assert bad["status"] == "invalid_input" and "not finite" in bad["message"]
    with pytest.raises(TypeError, match="lethal must be a bool array"):
        core.select_waypoint(flat, flat, 0.5, (20, 20), (0.0, 0.0))
    with pytest.raises(core.ParameterError, match="unknown parameter 'gama_explore'"):
        core.select_waypoint(flat, free, 0.5, (20, 20), (0.0, 0.0), {"gama_explore": 60.0})
    fields = {f["name"]: f for f in core.planner_param_fields()}
    assert fields["gamma_explore"]["unit"] == "deg" and fields["gamma_explore"]["default"] == 90.0


# ---- bad maps: every input reaches the planner through makePlannerMap() ------------------------
bad_value = st.sampled_from([0.0, 1.0, 99.0, -1.0, math.nan, math.inf, -math.inf])


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    n=st.sampled_from([2, 4, 7, 40]),
    shapes=st.lists(st.sampled_from([None, (4, 4), (40, 39), (40, 40)]), min_size=3, max_size=3),
    cost_cell=bad_value,
    elevation_cell=bad_value,
    resolution=st.sampled_from([0.5, 0.0, -0.5, math.nan, math.inf]),
    pose=st.sampled_from([(0.0, 0.0, 0.0), (1e9, 0.0, 3.0), (math.nan, 0.0, 0.0)]),
)
def test_malformed_maps_are_refused_with_a_reason_never_crash(
    n, shapes, cost_cell, elevation_cell, resolution, pose
):
    """The bindings' door to the planner is the nodes' and the plugin's (makePlannerMap()): any
    shape, NaN, inf, negative cost or degenerate mapping either plans (a finite command, a known
    status) or raises ValueError naming what is wrong, and never crashes."""
    rng = np.random.default_rng(n)
    cost = rng.uniform(0, 100, (n, n)).astype(np.float32)
    cost[0, 0] = cost_cell
    lethal = np.zeros(shapes[0] or (n, n), bool)
    elevation = None if shapes[1] is None else rng.normal(0, 0.3, shapes[1]).astype(np.float32)
    if elevation is not None:
        elevation.flat[0] = elevation_cell
    observed = None if shapes[2] is None else np.ones(shapes[2], bool)
    planner = core.LocalPlanner()
    planner.set_goal((5.0, 0.0))
    try:
        mapping = core.CellMapping.heading_aligned(n, resolution, *pose)
        out = planner.compute_velocity(
            cost, lethal, mapping, 1, (*pose[:2], pose[2], 0.0, 0.0),
            elevation=elevation, observed=observed,
        )  # fmt: skip
    except ValueError as error:
        assert str(error)  # refused, saying why
        return
    assert math.isfinite(out["v"]) and math.isfinite(out["omega"])
    assert out["status"] in {"moving", "recovering", "goal_reached", "no_safe_waypoint",
                             "no_feasible_sample", "invalid_input", "no_goal"}  # fmt: skip
