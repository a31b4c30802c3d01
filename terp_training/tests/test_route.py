"""The memory of the ground seen (cost-map core) and the route over it (planner core), through
the bindings the benchmark and the simulator use."""

from __future__ import annotations

import numpy as np
import pytest

from terp_training import core


def _frame_with_wall(n: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """E [m] of a flat frame with a 1 m wall across it 5 m ahead, its middle 6 m wide."""
    e = np.zeros((n, n), np.float32)
    e[n // 2 - 10, n // 2 - 6 : n // 2 + 6] = 1.0  # row n/2 - 10: 5 m ahead at 0.5 m
    return e, np.ones((n, n), bool)


def test_the_memory_holds_each_frame_where_it_was_seen_and_clears_with_the_octomap():
    cm = core.TerrainCostmap({})
    e, observed = _frame_with_wall()
    frame = cm.compute_from_elevation(e, observed, pose=(10.0, -4.0, 2.0, 0.0))
    assert frame.lethal.any() and cm.memory_tiles > 0
    assert cm.memory_bytes == cm.memory_tiles * 64 * 64 * 9
    w = cm.memory_window(0.0, -15.0, 21.0, 7.0)
    mapping = w["mapping"]
    # The wall 5 m ahead of (10, -4) facing +x: world x = 15, y in [-7, -1).
    for y in (-6.5, -4.0, -1.5):
        r, c = mapping.cell_of((15.0, y))
        assert w["lethal"][r, c], y
        assert w["elevation"][r, c] == pytest.approx(3.0)  # E 1 m + the reference height 2 m
    r, c = mapping.cell_of((12.0, -4.0))
    assert w["observed"][r, c] and not w["lethal"][r, c]
    assert w["elevation"][r, c] == pytest.approx(2.0)
    r, c = mapping.cell_of((20.5, 6.5))  # beyond the frame's 10 m: never seen
    assert not w["observed"][r, c] and w["cost"][r, c] == 0.0
    cm.clear()
    assert cm.memory_tiles == 0
    assert not cm.memory_window(0.0, -15.0, 21.0, 7.0)["observed"].any()
    assert core.TerrainCostmap({"memory_extent": 0.0}).memory_window(0, 0, 1, 1) is None
    with pytest.raises(ValueError, match="memory_extent"):
        core.TerrainCostmap({"memory_extent": 5.0})


def test_the_route_goes_round_the_wall_the_memory_holds_and_is_blocked_by_a_new_one():
    cm = core.TerrainCostmap({})
    e, observed = _frame_with_wall()
    cm.compute_from_elevation(e, observed, pose=(10.0, -4.0, 0.0, 0.0))
    w = cm.memory_window(0.0, -15.0, 21.0, 7.0)
    args = (w["cost"], w["lethal"], w["mapping"])
    route = core.plan_route(*args, (10.0, -4.0), (19.0, -4.0), {}, w["elevation"], w["observed"])
    assert route["ok"] and route["reaches_goal"], route["message"]
    points = route["points"]
    assert np.allclose(points[-1], (19.0, -4.0))
    # Round an end of the wall (y < -7 or y > -1) where it crosses x = 15.
    near = points[np.abs(points[:, 0] - 15.0) < 0.3]
    assert len(near) and np.all((near[:, 1] < -7.0) | (near[:, 1] > -1.0))
    assert route["cost"] > 9.0 and route["cells_settled"] > 0
    assert not core.route_blocked(points, *args, (10.0, -4.0))
    lethal = w["lethal"].copy()
    for x, y in points[len(points) // 2 : len(points) // 2 + 1]:
        r, c = w["mapping"].cell_of((x, y))
        lethal[r, c] = True
    assert core.route_blocked(points, w["cost"], lethal, w["mapping"], (10.0, -4.0))
    # Unknown ground at cost 0 vs the default (30): never-seen cells cost what it says.
    cheap = core.plan_route(
        *args, (10.0, -4.0), (20.5, 6.5), {"unknown_cost": 0.0}, w["elevation"], w["observed"]
    )
    dear = core.plan_route(*args, (10.0, -4.0), (20.5, 6.5), {}, w["elevation"], w["observed"])
    assert cheap["cost"] < dear["cost"]


def test_the_local_planner_follows_a_plan_and_a_new_goal_drops_it():
    planner = core.LocalPlanner({})
    plan = np.array([[0.5 * i, 0.0] for i in range(30)])
    planner.set_plan(plan)
    assert np.array_equal(planner.plan, plan)
    assert planner.goal_reached((14.5, 0.0, 0.0, 0.0, 0.0))  # the plan's end
    assert not planner.goal_reached((5.0, 0.0, 0.0, 0.0, 0.0))
    planner.set_goal((1.0, 1.0))
    assert len(planner.plan) == 0
    planner.set_plan(np.zeros((0, 2)))
    assert not planner.goal_reached((1.0, 1.0, 0.0, 0.0, 0.0))


def test_a_baselines_memory_is_the_same_code_as_the_costmaps():
    # The route setting keeps each baseline's own grids in a core.TerrainMemory: fed TERP's
    # frame, it holds what the cost-map core's own memory holds, cell for cell.
    cm = core.TerrainCostmap({})
    e, observed = _frame_with_wall()
    pose = (3.0, 7.0, 1.0, 0.7)
    frame = cm.compute_from_elevation(e, observed, pose=pose)
    memory = core.TerrainMemory(0.5, 200.0)
    mapping = core.CellMapping.heading_aligned(40, 0.5, pose[0], pose[1], pose[3])
    memory.update(
        mapping, frame.elevation, 1.0, frame.cost_scaled, frame.lethal, frame.observed, pose[:2]
    )
    ours, theirs = memory.window(-12, -8, 18, 22), cm.memory_window(-12, -8, 18, 22)
    for key in ("elevation", "cost", "lethal", "observed"):
        assert np.array_equal(ours[key], theirs[key]), key
    assert ours["observed"].sum() > 1500
    assert memory.tiles == cm.memory_tiles and memory.max_tiles == cm.memory_max_tiles


def test_the_local_goal_is_where_the_plan_leaves_the_map():
    plan = np.array([[0.5 * i, 0.0] for i in range(61)])  # 0 .. 30 m along x
    mapping = core.CellMapping.heading_aligned(40, 0.5)  # x in [-9.75, 10.25) ahead
    assert core.plan_local_goal(plan, (0.0, 0.0), mapping, 40, 40) == (10.5, 0.0)
    assert core.plan_local_goal(plan, (25.0, 0.0), mapping, 40, 40) == (25.0, 0.0)  # from there on
    assert core.plan_local_goal(plan[:10], (0.0, 0.0), mapping, 40, 40) == (4.5, 0.0)  # the end
    assert core.plan_local_goal(np.zeros((0, 2)), (0.0, 0.0), mapping, 40, 40) is None


# ---- the benchmark's route setting (eval.route) --------------------------------------------------
def _drive(method, steps: int = 40):
    from terp_training.sim.navigation import NavigationSim, SimConfig

    sim = NavigationSim(SimConfig(families=("medium",), perception="ground_truth"))
    try:
        step = sim.reset(np.random.default_rng(3), family="medium")
        method.start(sim)
        snapshots = []
        for _ in range(steps):
            step = sim.step(*method.act(sim, step))
            snapshots.append(method.snapshot())
            if sim.done:
                break
        return sim.task.goal, step, snapshots
    finally:
        sim.close()


@pytest.mark.parametrize("key", ["dwa", "ego_graph", "terp"])
def test_in_the_route_setting_a_method_follows_a_route_to_the_goal_over_what_it_saw(key):
    from terp_training.eval.methods import make_method

    method = make_method(key, route=True)
    assert method.configuration()["setting"] == "route"
    goal, step, snapshots = _drive(method)
    follower = method.follower
    assert follower.routes >= 4  # 4 s: planned at least once a second
    assert follower.last["ok"] and follower.last["reaches_goal"], follower.last
    route = snapshots[-1]["route"]
    assert np.allclose(route[-1], goal)
    assert np.linalg.norm(route[0] - (step.state.x, step.state.y)) < 2.0
    window = follower.window(None, step, goal) if follower.memory is not None else None
    if window is not None:  # the baselines' own memory holds what they saw
        assert window["observed"].sum() > 1000
    assert make_method(key).configuration()["setting"] == "local"


def test_the_route_setting_is_recorded_and_refused_where_it_cannot_run():
    from terp_training.eval.runner import Settings

    assert Settings(setting="route").method_kwargs("dwa") == {"route": True}
    assert "route" not in Settings(setting="route").method_kwargs("attn_drl")
    assert "route" not in Settings().method_kwargs("terp")
    with pytest.raises(ValueError, match="setting"):
        Settings(setting="global")
    # Through ROS the graph decides: the nodes plan to the goal, move_base follows its plan.
    with pytest.raises(ValueError, match="runs the local setting"):
        Settings(setting="route", runner="ros")
    with pytest.raises(ValueError, match="always follows its global plan"):
        Settings(runner="move_base")
    assert Settings(setting="route", runner="move_base").runner == "move_base"


def test_a_route_that_cannot_reach_the_goal_still_ends_at_it():
    # The remembered ground walls the goal in (a ring of lethal cells round it): the route goes
    # as near as the memory allows and then to the goal itself, so that the method does not stop
    # at the route's end; from near, its own window decides.
    from types import SimpleNamespace

    from terp_training.eval.route import RouteFollower

    follower = RouteFollower()
    n = 40
    mapping = core.CellMapping.heading_aligned(n, 0.5, 5.0, 0.0, 0.0)
    centres = mapping.centres(n, n)
    ring = np.abs(np.hypot(centres[..., 0] - 8.0, centres[..., 1]) - 2.0) < 0.4
    zeros = np.zeros((n, n), np.float32)
    follower.memory.update(mapping, zeros, 0.0, zeros, ring, np.ones((n, n), bool), (5.0, 0.0))
    step = SimpleNamespace(state=SimpleNamespace(t=0.0, x=0.0, y=0.0))
    points = follower.update(None, step, (8.0, 0.0))
    assert follower.last["ok"] and not follower.last["reaches_goal"]
    assert np.allclose(points[-1], (8.0, 0.0))
    assert np.hypot(points[-2, 0] - 8.0, points[-2, 1]) > 2.0  # outside the ring before it


def test_the_planner_benchmark_reports_the_routes_cost_and_the_memorys_bound():
    from terp_training.bench.planner import route

    r = route(repeats=1, maps=1)
    assert r["route_cells_settled_median"] > 100  # a 30 m route over the window
    assert r["route_ms_per_cycle"] == pytest.approx(r["route_ms"] / 10, abs=1e-3)
    # A 1 km drive keeps what lies within 100 m of the robot only: a few tiles of the 64.
    assert 0 < r["memory_bytes_after_1km"] <= r["memory_max_bytes"] / 4
    assert r["memory_max_bytes"] == 64 * 64 * 64 * 9


def test_the_route_stays_in_the_operating_area():
    # A wall across the line, 5 m long; the ground round its ends was never seen (unknown, which
    # the route admits at unknown_cost). Without bounds the route goes round an end; where the
    # terrain ends 0.5 m beyond the wall's ends it may not (the episode would end off the map):
    # every point before the goal lies within the terrain less the map margin and the inflation.
    from types import SimpleNamespace

    from terp_training.eval.route import RouteFollower, operating_area

    n = 40
    mapping = core.CellMapping.heading_aligned(n, 0.5, 5.0, 0.0, 0.0)
    centres = mapping.centres(n, n)
    wall = (np.abs(centres[..., 0] - 5.0) < 0.3) & (np.abs(centres[..., 1]) < 2.5)
    seen = np.abs(centres[..., 1]) < 2.5
    zeros = np.zeros((n, n), np.float32)
    step = SimpleNamespace(state=SimpleNamespace(t=0.0, x=0.0, y=0.0))
    sim = SimpleNamespace(
        terrain=SimpleNamespace(extent=(-2.0, 12.0, -3.0, 3.0)),
        config=SimpleNamespace(task=SimpleNamespace(map_margin=0.5)),
    )
    assert operating_area(sim) == (-1.5, -2.5, 11.5, 2.5)
    assert operating_area(None) is None
    ends = {}
    for name, world in (("unbounded", None), ("terrain", sim)):
        follower = RouteFollower()
        follower.memory.update(mapping, zeros, 0.0, zeros, wall, seen, (5.0, 0.0))
        points = follower.update(world, step, (10.0, 0.0))
        assert follower.last["ok"], follower.last
        ends[name] = (np.abs(points[:-1, 1]).max(), follower.last["reaches_goal"])
    assert ends["unbounded"][0] > 2.5 and ends["unbounded"][1]  # round an end, over the unknown
    assert ends["terrain"][0] <= 2.5 and not ends["terrain"][1]
    # The route's map ends inflation_radius (0.55 m) inside the area: its edge is kept as far
    # away as a lethal cell is.
    w = follower.window(sim, step, (10.0, 0.0))
    centres = w["mapping"].centres(*w["cost"].shape)
    assert np.abs(centres[..., 1]).max() <= 2.5 - 0.55
