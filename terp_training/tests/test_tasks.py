"""The benchmark's tasks: straight-line statistics by hand, hazard families, the task rule, the
oracle and the anchors."""

import math
from pathlib import Path

import numpy as np
import pytest

from terp_training.eval import table
from terp_training.eval.anchors import FollowerParams, Oracle, PathFollower, StraightLine
from terp_training.eval.tasks import (
    NoTask,
    benchmark_episode,
    benchmark_task,
    oracle_costs,
    oracle_path,
    wants_hazard,
)
from terp_training.protocol import eval_episodes
from terp_training.sim.navigation import NavigationSim, SimConfig
from terp_training.sim.straight_line import line_stats, strip_mask
from terp_training.sim.task import Task, TaskParams
from terp_training.sim.terrain import HAZARD_HEIGHT_RANGE, Terrain, TerrainParams

RES = 0.2


def flat(size: float = 20.0) -> np.ndarray:
    n = round(size / RES) + 1
    return np.zeros((n, n))


def terrain(heights: np.ndarray) -> Terrain:
    half = (heights.shape[0] - 1) * RES / 2
    return Terrain(heights, RES, (-half, -half))


def wall_terrain(x: float, height: float, gap: tuple[float, float] | None = None) -> Terrain:
    """Flat 20 m ground with a 0.4 m thick wall across it at world x (a gap in y optional)."""
    h = flat()
    t = terrain(h)
    xs = t.origin[0] + np.arange(h.shape[1]) * RES
    ys = t.origin[1] + np.arange(h.shape[0]) * RES
    wall = np.broadcast_to(np.abs(xs[None, :] - x) <= 0.25, h.shape)  # 3 samples
    if gap is not None:
        wall = wall & ~((ys[:, None] > gap[0]) & (ys[:, None] < gap[1]))
    return terrain(np.where(wall, height, 0.0))


def plane(slope_deg: float) -> Terrain:
    """Ground rising along +x at `slope_deg`."""
    h = flat()
    x = np.arange(h.shape[1]) * RES
    return terrain(np.broadcast_to(x * math.tan(math.radians(slope_deg)), h.shape).copy())


# ---- straight-line statistics ------------------------------------------------------------------
def test_a_wall_across_the_line_is_a_step_hazard_and_one_beside_it_is_not():
    t = wall_terrain(0.0, 0.4)
    across = line_stats(t, (-5.0, 0.0), (5.0, 0.0))
    assert across.max_step_m == pytest.approx(0.4)
    assert across.max_protrusion_m == pytest.approx(0.4)  # under the body, wheels either side
    assert across.hazard and not across.drivable
    beside = line_stats(t, (2.0, -5.0), (2.0, 5.0))  # parallel to the wall, 2 m away
    assert beside.max_step_m == 0.0 and beside.max_tilt_deg == 0.0
    assert beside.max_protrusion_m == 0.0
    assert beside.drivable and not beside.hazard
    # 0.3 m from the wall's face (0.2 m) the strip's edge reaches it: 1.5 m away it does not.
    assert line_stats(t, (0.5, -5.0), (0.5, 5.0)).hazard
    assert not line_stats(t, (1.7, -5.0), (1.7, 5.0)).hazard


def test_tilt_of_a_plane_is_pitch_along_the_fall_line_and_roll_across_it():
    t = plane(20.0)
    up = line_stats(t, (-5.0, 0.0), (5.0, 0.0))
    side = line_stats(t, (0.0, -5.0), (0.0, 5.0))
    assert up.max_tilt_deg == pytest.approx(20.0, abs=0.01)  # pitch
    assert side.max_tilt_deg == pytest.approx(20.0, abs=0.01)  # roll
    assert up.max_slope_deg == pytest.approx(20.0, abs=0.01)
    assert up.max_step_m == pytest.approx(RES * math.tan(math.radians(20.0)))
    # The core stands the robot on float32 heights: a few of their roundings, no more.
    float_heights = 4 * float(np.finfo(np.float32).eps) * float(np.abs(t.heights).max())
    assert up.max_protrusion_m == pytest.approx(0.0, abs=float_heights)  # touches no chassis
    assert up.drivable and side.drivable
    diagonal = line_stats(t, (-3.0, -3.0), (3.0, 3.0))
    pitch = math.degrees(math.atan(math.tan(math.radians(20.0)) * math.cos(math.pi / 4)))
    assert diagonal.max_tilt_deg == pytest.approx(pitch, abs=0.01)  # pitch, roll equal here
    assert up.kind == "clear" and up.clear
    # 35 deg: beyond the 30 deg limit by more than the 3 deg margin, nothing under the chassis.
    steep_plane = plane(35.0)
    steep = line_stats(steep_plane, (-5.0, 0.0), (5.0, 0.0))
    float_heights = 4 * float(np.finfo(np.float32).eps) * float(np.abs(steep_plane.heights).max())
    assert steep.max_protrusion_m == pytest.approx(0.0, abs=float_heights) and steep.hazard
    # Within 3 deg of the limit either side: marginal, asked for by no task.
    over, under = (line_stats(plane(a), (-5.0, 0.0), (5.0, 0.0)) for a in (32.0, 28.0))
    assert (over.kind, over.drivable) == ("marginal", False)
    assert (under.kind, under.drivable) == ("marginal", True)
    assert not (over.hazard or over.clear or under.hazard or under.clear)


def test_strip_is_the_samples_within_half_its_width():
    t = terrain(flat())
    mask = strip_mask(t, (-2.0, 0.0), (2.0, 0.0), 0.6)
    ys = t.origin[1] + np.nonzero(mask)[0] * RES
    xs = t.origin[0] + np.nonzero(mask)[1] * RES
    assert set(np.round(ys, 6)) == {-0.2, 0.0, 0.2}
    assert xs.min() == pytest.approx(-2.2) and xs.max() == pytest.approx(2.2)
    with pytest.raises(ValueError, match="does not cross"):
        line_stats(t, (50.0, 50.0), (60.0, 50.0))


# ---- terrains -----------------------------------------------------------------------------------
@pytest.mark.parametrize("family", ["low", "medium"])
def test_low_and_medium_ground_carry_hazards(family):
    for seed in range(3):
        h = Terrain.generate(family, seed).heights
        step = max(np.abs(np.diff(h, axis=0)).max(), np.abs(np.diff(h, axis=1)).max())
        assert step >= HAZARD_HEIGHT_RANGE[0] - 0.05, (family, seed, step)


def test_variants_redraw_the_terrain_of_one_seed():
    a, b = Terrain.generate("high", 3), Terrain.generate("high", 3, variant=0)
    assert np.array_equal(a.heights, b.heights) and a.variant == 0
    c = Terrain.generate("high", 3, variant=1)
    assert c.variant == 1 and not np.array_equal(a.heights, c.heights)
    with pytest.raises(ValueError, match="variant"):
        Terrain.generate("high", 3, variant=-1)
    # Slope and stable mask are computed once per terrain (task sampling asks at every draw),
    # read-only, and per argument set.
    assert a.slope_deg() is a.slope_deg() and not a.slope_deg().flags.writeable
    assert a.stable_mask(10.0, margin=4.0) is a.stable_mask(10.0, margin=4.0)
    assert not np.array_equal(a.stable_mask(10.0), a.stable_mask(20.0))


# ---- the task rule ------------------------------------------------------------------------------
@pytest.mark.parametrize("family", ["low", "medium", "high", "curb"])
def test_even_episodes_have_a_hazard_odd_ones_a_clear_line(family):
    episodes = [e for e in eval_episodes("validation", ["low", "medium", "high", "curb"], 4)
                if e.family == family]  # fmt: skip
    hazards = []
    for index, e in enumerate(episodes):
        ep = benchmark_episode(family, e.seed, index)
        hazards.append(ep.task.line.hazard)
        assert ep.task.line.hazard == wants_hazard(index)
        assert ep.task.line.kind == ("hazard" if wants_hazard(index) else "clear")
        again = line_stats(ep.terrain, ep.task.task.start, ep.task.task.goal)
        assert again == ep.task.line  # recorded statistics = the terrain's
        if ep.task.line.hazard:
            assert oracle_path(ep.terrain, ep.task.task.start, ep.task.task.goal) is not None
        twin = benchmark_episode(family, e.seed, index)
        assert twin.task == ep.task and np.array_equal(twin.terrain.heights, ep.terrain.heights)
        assert twin.rng.random() == ep.rng.random()  # sim.reset continues the same stream
    # Half the tasks ask for a hazard, alternating from the first (the rule itself, spelt out).
    assert hazards == [True, False] * (len(episodes) // 2)


def test_no_hazard_on_flat_ground_is_a_documented_refusal():
    t = terrain(flat(30.0))
    with pytest.raises(NoTask, match="a solvable hazard in 5 draws"):
        benchmark_task(t, np.random.default_rng(0), True, TaskParams(min_goal_distance=5,
                       max_goal_distance=10), max_draws=5)  # fmt: skip
    found = benchmark_task(
        t, np.random.default_rng(0), False, TaskParams(min_goal_distance=5, max_goal_distance=10)
    )
    assert found.draws == 1 and found.line.drivable


# ---- the oracle ---------------------------------------------------------------------------------
def test_oracle_goes_through_the_gap_and_gives_up_on_a_closed_wall():
    open_wall = wall_terrain(0.0, 0.5, gap=(2.0, 4.0))
    path = oracle_path(open_wall, (-5.0, 0.0), (5.0, 0.0))
    assert path is not None
    assert tuple(path[0]) == (-5.0, 0.0) and tuple(path[-1]) == (5.0, 0.0)
    crossing = path[np.argmin(np.abs(path[:, 0]))]
    assert 2.0 < crossing[1] < 4.0
    costs = oracle_costs(open_wall)
    rows = np.rint((path[:, 1] - open_wall.origin[1]) / RES).astype(int)
    cols = np.rint((path[:, 0] - open_wall.origin[0]) / RES).astype(int)
    assert np.isfinite(costs[rows, cols]).all()
    assert oracle_path(wall_terrain(0.0, 0.5), (-5.0, 0.0), (5.0, 0.0)) is None
    # the wall is an obstacle grown by the robot's half width; flat ground costs 1 per metre
    assert np.isinf(costs[50, 50 + 3]) and costs[50, 50 - 20] == 1.0


# ---- the anchors --------------------------------------------------------------------------------
def test_follower_drives_along_turns_in_place_and_keeps_going_forward():
    f = PathFollower(np.array([[0.0, 0.0], [10.0, 0.0]]), FollowerParams())
    assert f.command(0.0, 0.0, 0.0) == (0.5, 0.0)
    v, omega = f.command(0.0, 0.0, math.pi)  # facing away: turn in place
    assert v == 0.0 and abs(omega) == pytest.approx(0.6)
    v, omega = f.command(3.0, -0.5, 0.0)  # right of the path: steer left
    assert v == 0.5 and omega > 0
    assert f.reached == pytest.approx(3.0)
    f.command(1.0, 0.0, 0.0)  # never goes back along the path
    assert f.reached == pytest.approx(3.0)
    with pytest.raises(ValueError, match="2 points"):
        PathFollower(np.zeros((1, 2)))


def test_straight_line_driver_hits_the_wall_the_oracle_drives_around():
    t = wall_terrain(0.0, 0.5, gap=(3.0, 5.0))
    task = Task((-5.0, 0.0), 0.0, (5.0, 0.0))
    assert line_stats(t, task.start, task.goal).hazard
    sim = NavigationSim(SimConfig(families=("flat",)))
    outcomes = {}
    try:
        for method in (StraightLine(), Oracle()):
            step = sim.reset(np.random.default_rng(0), terrain=t, task=task)
            method.start(sim)
            while not sim.done:
                step = sim.step(*method.act(sim, step))
            outcomes[method.key] = sim.outcome.value
    finally:
        sim.close()
    assert outcomes == {"straight_line": "collision", "oracle": "success"}


# ---- three-way tables ---------------------------------------------------------------------------
def _row(method, seed, success, hazard):
    line = {"max_slope_deg": 40.0 if hazard else 5.0, "max_step_m": 0.3 if hazard else 0.02,
            "max_tilt_deg": 20.0, "max_protrusion_m": 0.3 if hazard else 0.0,
            "drivable": not hazard, "hazard": hazard, "kind": "hazard" if hazard else "clear",
            "draws": 2, "unsolvable": 1 if hazard else 0, "variant": 0}  # fmt: skip
    return {"method": method, "scenario": "low", "seed": seed, "index": seed, "success": success,
            "outcome": "success" if success else "collision", "ceg_m": 1.0,
            "normalized_length": 1.0, "heading_deviation_rad": 0.1, "plan_ms_median": 1.0,
            "plan_ms_p95": 1.0, "map_ms_median": 1.0, "line": line}  # fmt: skip


def test_three_way_tables_split_by_the_line():
    rows = [_row("dwa", s, s % 2 == 1, s % 2 == 0) for s in range(6)]
    rows += [_row("terp", s, True, s % 2 == 0) for s in range(6)]
    rows += [_row("straight_line", s, s % 2 == 1, s % 2 == 0) for s in range(6)]
    hazard = table.summarize(table.subset(rows, "hazard"))
    clear = table.summarize(table.subset(rows, "clear"))
    assert hazard[("dwa", "low")]["success"].value == 0.0
    assert hazard[("terp", "low")]["success"].value == 100.0
    assert clear[("dwa", "low")]["success"].value == 100.0
    assert hazard[("dwa", "low")]["episodes"] == 3
    text = table.subsets_markdown(table.summaries(rows))
    assert "hazard on the straight line" in text and "Straight-line driver" in text
    tasks = table.tasks_markdown(rows)
    assert "| Low | 6 | 3 | " in tasks and "| 12 | 3 | 0 |" in tasks
    (q,) = table.paired(table.subset(rows, "hazard"))["low"]  # anchors are not paired
    assert (q.a, q.b, q.only_a, q.only_b) == ("dwa", "terp", 0, 3)
    assert table.subset([{"method": "dwa"}], "hazard") == []
    marginal = _row("dwa", 9, True, False)
    marginal["line"]["kind"] = "marginal"
    assert table.subset([marginal], "clear") == table.subset([marginal], "hazard") == []
    old = _row("dwa", 9, True, False)
    del old["line"]["kind"]  # rows made before lines had a kind
    assert table.subset([old], "clear") == [old]
    with pytest.raises(ValueError, match="subset"):
        table.subset(rows, "steep")


@pytest.mark.parametrize("family", ["low", "medium"])
def test_hazards_sit_on_the_seeds_own_ground(family):
    bare = Terrain.generate(family, 7, TerrainParams(hazards=False)).heights
    rough = Terrain.generate(family, 7).heights
    changed = rough != bare
    assert 0.005 < changed.mean() < 0.3  # features cover some of the ground, not all of it
    assert np.abs(rough - bare).max() >= HAZARD_HEIGHT_RANGE[0]
    for name in ("high", "curb"):  # no hazards added: their own danger is the hills and kerbs
        assert np.array_equal(
            Terrain.generate(name, 7).heights,
            Terrain.generate(name, 7, TerrainParams(hazards=False)).heights,
        )


# ---- terp-tasks and terp-sweep -------------------------------------------------------------------
def test_task_report_writes_the_statistics_and_the_pictures(tmp_path):
    from terp_training.eval import task_report

    assert task_report.main(["--out", str(tmp_path), "--episodes", "2", "--no-progress"]) == 0
    text = (tmp_path / "tasks.md").read_text()
    for label in (
        "| Low | 2 | 1 |",
        "| Medium | 2 | 1 |",
        "| High | 2 | 1 |",
        "| City curb | 2 | 1 |",
    ):
        assert label in text  # two tasks per scenario, one with a hazard
    assert (tmp_path / "terrains.png").stat().st_size > 10_000


def test_sweep_picks_by_arrivals_then_hazard_arrivals_then_ceg():
    from terp_training.eval import sweep

    def rows(successes, hazard_ok, ceg):
        out = []
        for i in range(4):
            r = _row("dwa", i, i < successes, i % 2 == 0)
            r["ceg_m"] = ceg
            out.append(r)
        if hazard_ok is not None:  # make the arrivals the hazard ones (seeds 0, 2)
            for r, ok in zip(out, (True, False, True, False) if hazard_ok else
                             (False, True, False, True), strict=True):  # fmt: skip
                r["success"] = ok
        return out

    runs = {0.15: rows(1, None, 1.0), 0.25: rows(2, True, 2.0), 0.5: rows(2, False, 1.0)}
    text, best = sweep.report("dwa", "obstacle_height", runs)
    assert best == 0.25  # as many arrivals as 0.5, more of them on hazard lines
    assert "| 0.25 (picked) |" in text and "| 2/4 | 2/2 |" in text
    runs[0.5] = rows(2, True, 1.5)  # tie on both counts: the lower CEG wins
    assert sweep.report("dwa", "obstacle_height", runs)[1] == 0.5
    runs[0.25] = rows(2, True, 1.501)  # a tie to the centimetre: the default stays
    assert sweep.report("dwa", "obstacle_height", runs, default=0.25)[1] == 0.25
    assert sweep.report("dwa", "obstacle_height", runs, default=0.5)[1] == 0.5
    assert sweep.default_of("dwa", "obstacle_height") == 0.5
    assert sweep.default_of("terp", "k1") is None  # the planner's parameters live in the core
    assert sweep.folder(tmp := Path("s"), "dwa", "obstacle_height", 0.25) == tmp / (
        "dwa.obstacle_height=0.25"
    )
