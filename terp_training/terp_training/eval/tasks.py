"""The benchmark's tasks: every episode's start and goal, chosen by a rule no method takes part in.

Episode i of a scenario asks for a hazard on the straight line when i is even and a clear line
when i is odd (`wants_hazard`), so at least half of any scenario's tasks have one and a planner
that only drives straight cannot succeed there. Tasks are drawn from the episode's seeded
generator (`sim.task.sample_task`) until one of the wanted kind comes up; a hazard task is kept
only when the oracle finds a path around the hazard on the true terrain (`oracle_path`), and
the tasks it could not solve are counted (`BenchmarkTask.unsolvable`). A clear line is solvable
by driving it. A terrain with no such task in `DRAWS_PER_TERRAIN` draws is redrawn (the seed's
next `Terrain.generate` variant, at most `MAX_VARIANTS`; `benchmark_episode`). Everything here
reads the terrain alone.

The oracle is the benchmark's upper anchor: the least-cost path on the true slope map (cells
steeper than `OracleParams.max_slope` or next to a step above the chassis clearance are
impassable, grown by the robot's half width; the rest cost more the steeper they are), found by
scikit-image's MCP (Dijkstra on the 8-connected terrain grid). `eval.anchors` drives it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import ndimage
from skimage.graph import MCP_Geometric

from terp_training.eval.scenarios import scenario_family
from terp_training.params import Params, param
from terp_training.sim.straight_line import LineParams, LineStats, line_stats
from terp_training.sim.task import Task, TaskParams, sample_task
from terp_training.sim.terrain import Terrain, TerrainParams


@dataclass(frozen=True)
class OracleParams(Params):
    max_slope: float = param(25.0, "deg", 1.0, 89.0, "steeper ground is impassable")
    inflation: float = param(0.45, "m", 0.0, 5.0, "impassable cells grown by this (half width)")
    slope_weight: float = param(4.0, "", 0.0, 1e3, "cost per metre: 1 + this (slope/max)^2")
    edge_margin: float = param(1.5, "m", 0.0, 20.0, "impassable within this of the edge")


def oracle_costs(
    terrain: Terrain, params: OracleParams | None = None, line: LineParams | None = None
) -> np.ndarray:
    """Cost per metre of every terrain sample; inf where the oracle may not drive."""
    p = params or OracleParams()
    step_limit = (line or LineParams()).clearance
    slope = terrain.slope_deg()
    h = terrain.heights
    step = np.zeros_like(h, dtype=bool)
    for axis in (0, 1):
        jump = np.abs(np.diff(h, axis=axis)) > step_limit
        pad_lo = [(0, 0), (0, 0)]
        pad_hi = [(0, 0), (0, 0)]
        pad_lo[axis], pad_hi[axis] = (1, 0), (0, 1)
        step |= np.pad(jump, pad_lo) | np.pad(jump, pad_hi)  # both samples of the pair
    blocked = (slope > p.max_slope) | step
    k = math.ceil(p.inflation / terrain.resolution)
    if k > 0:
        yy, xx = np.mgrid[-k : k + 1, -k : k + 1]
        disc = (xx**2 + yy**2) * terrain.resolution**2 <= p.inflation**2
        blocked = ndimage.binary_dilation(blocked, structure=disc)
    x, y = terrain.sample_axes()
    blocked |= ~terrain.contains(x[None, :], y[:, None], margin=p.edge_margin)
    cost = 1.0 + p.slope_weight * (slope / p.max_slope) ** 2
    return np.where(blocked, np.inf, cost)


def _index(terrain: Terrain, point) -> tuple[int, int]:
    rows, cols = terrain.shape
    j = round((point[0] - terrain.origin[0]) / terrain.resolution)
    i = round((point[1] - terrain.origin[1]) / terrain.resolution)
    return int(np.clip(i, 0, rows - 1)), int(np.clip(j, 0, cols - 1))


def oracle_path(
    terrain: Terrain, start, goal, costs: np.ndarray | None = None
) -> np.ndarray | None:
    """The least-cost path from `start` to `goal` (world [m]) as (k, 2) world points, start
    and goal included; None when every path crosses impassable ground. `costs`: from
    oracle_costs (computed here when not given)."""
    costs = oracle_costs(terrain) if costs is None else costs
    a, b = _index(terrain, start), _index(terrain, goal)
    if not (np.isfinite(costs[a]) and np.isfinite(costs[b])):
        return None
    mcp = MCP_Geometric(costs, fully_connected=True)
    cumulative, _ = mcp.find_costs([a], [b])
    if not np.isfinite(cumulative[b]):
        return None
    cells = np.asarray(mcp.traceback(b), dtype=float)
    world = np.column_stack(
        [
            terrain.origin[0] + cells[:, 1] * terrain.resolution,
            terrain.origin[1] + cells[:, 0] * terrain.resolution,
        ]
    )
    return np.vstack([start, world[1:-1], goal]) if len(world) > 2 else np.array([start, goal])


DRAWS_PER_TERRAIN = 100
MAX_VARIANTS = 20


def wants_hazard(index: int) -> bool:
    """Whether episode `index` of a scenario asks for a hazard on its straight line."""
    return index % 2 == 0


@dataclass(frozen=True)
class BenchmarkTask:
    task: Task
    line: LineStats
    draws: int  # tasks drawn until this one (this one included)
    unsolvable: int  # hazard tasks among them the oracle found no path for
    variant: int = 0  # the terrain's Terrain.generate variant

    def as_dict(self) -> dict[str, float | bool | int | None]:
        return {
            **self.line.as_dict(),
            "draws": self.draws,
            "unsolvable": self.unsolvable,
            "variant": self.variant,
        }


def benchmark_task(
    terrain: Terrain,
    rng: np.random.Generator,
    hazard: bool,
    task_params: TaskParams | None = None,
    line_params: LineParams | None = None,
    oracle_params: OracleParams | None = None,
    max_draws: int = DRAWS_PER_TERRAIN,
) -> BenchmarkTask:
    """The first task drawn from `rng` whose line has a hazard (`hazard`) or is clear (never a
    marginal one, sim.straight_line), and, for a hazard, that the oracle can solve. NoTask after
    `max_draws` draws."""
    task_params = task_params or TaskParams()
    costs = None
    unsolvable = 0
    for draw in range(1, max_draws + 1):
        task = sample_task(terrain, rng, task_params)
        stats = line_stats(terrain, task.start, task.goal, line_params)
        if stats.kind != ("hazard" if hazard else "clear"):  # marginal lines are never asked for
            continue
        if hazard:
            if costs is None:
                costs = oracle_costs(terrain, oracle_params, line_params)
            if oracle_path(terrain, task.start, task.goal, costs) is None:
                unsolvable += 1
                continue
        return BenchmarkTask(task, stats, draw, unsolvable)
    raise NoTask(terrain, hazard, max_draws, unsolvable)


class NoTask(RuntimeError):
    """A terrain without a task of the wanted kind in the draws allowed."""

    def __init__(self, terrain: Terrain, hazard: bool, draws: int, unsolvable: int) -> None:
        kind = "a solvable hazard" if hazard else "a clear line"
        super().__init__(
            f"no task with {kind} in {draws} draws on this {terrain.family} terrain (seed "
            f"{terrain.seed}, variant {terrain.variant}; {unsolvable} hazard tasks the oracle "
            "could not solve)"
        )
        self.draws, self.unsolvable = draws, unsolvable


@dataclass
class BenchmarkEpisode:
    terrain: Terrain
    task: BenchmarkTask
    rng: np.random.Generator  # the episode's generator after the task draws (sim.reset's)


def benchmark_episode(
    scenario: str,
    seed: int,
    index: int,
    terrain_params: TerrainParams | None = None,
    task_params: TaskParams | None = None,
) -> BenchmarkEpisode:
    """Episode `index` of `scenario` with terrain seed `seed`: its terrain and its task of the
    kind `wants_hazard(index)` asks for, the terrain redrawn (variants 1, 2, ...) while it has
    none in DRAWS_PER_TERRAIN draws. Every draw comes from generators seeded by `seed` (and the
    variant), so every method and every run gets the same episode."""
    hazard = wants_hazard(index)
    draws = unsolvable = 0
    family = scenario_family(scenario)
    for variant in range(MAX_VARIANTS):
        terrain = Terrain.generate(family, seed, terrain_params, variant)
        rng = np.random.default_rng(seed if variant == 0 else [seed, variant])
        try:
            found = benchmark_task(terrain, rng, hazard, task_params)
        except NoTask as none:
            draws += none.draws
            unsolvable += none.unsolvable
            continue
        task = replace(
            found,
            draws=draws + found.draws,
            unsolvable=unsolvable + found.unsolvable,
            variant=variant,
        )
        return BenchmarkEpisode(terrain, task, rng)
    kind = "a solvable hazard" if hazard else "a clear line"
    raise RuntimeError(
        f"no {scenario} terrain of seed {seed} has a task with {kind} in {MAX_VARIANTS} "
        f"variants x {DRAWS_PER_TERRAIN} draws ({unsolvable} hazard tasks the oracle could "
        "not solve)"
    )
