"""One navigation episode in simulation: terrain, Husky, perception, moving obstacles, outcome.

`NavigationSim` is what the Gymnasium envs, the demo and the evaluation drive:

    sim = NavigationSim(SimConfig(perception="lidar"))
    first = sim.reset(np.random.default_rng(0), family="high")
    while not sim.done:
        step = sim.step(v, omega)           # StepResult: state, frame, outcome, ...
    sim.metrics()                           # paper Sec. V-B metrics of the episode
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from terp_training.eval.tasks import NoTask, benchmark_task
from terp_training.params import Params, param
from terp_training.sim.kinematic import KinematicWorld
from terp_training.sim.lidar import LidarParams
from terp_training.sim.metrics import Trajectory, episode_metrics, goal_angle, wrap_angle
from terp_training.sim.perception import Perception
from terp_training.sim.task import Outcome, OutcomeDetector, Task, TaskParams, sample_task
from terp_training.sim.terrain import FAMILIES, Terrain, TerrainParams
from terp_training.sim.world import HuskyParams, HuskyState, HuskyWorld

PHYSICS = ("pybullet", "kinematic")
TASK_DRAWS = ("uniform", "benchmark")


@dataclass(frozen=True)
class ObstacleParams(Params):
    count: int = param(0, "", 0, 50, "moving obstacles crossing the start-goal line")
    radius: float = param(0.3, "m", 0.05, 3.0, "cylinder radius")
    height: float = param(1.0, "m", 0.1, 5.0, "cylinder height")
    min_speed: float = param(0.2, "m/s", 0.0, 3.0, "slowest obstacle")
    max_speed: float = param(0.5, "m/s", 0.0, 3.0, "fastest obstacle")
    sweep: float = param(4.0, "m", 0.5, 50.0, "each walks +- this across the line")
    in_true_maps: bool = param(
        False, "", None, None,
        "ground-truth maps hold the cylinders too (as the LiDAR's do); off, only the laser's "
        "frames show them, as the DWA-RL policy was trained",
    )  # fmt: skip


@dataclass(frozen=True)
class SimConfig:
    """Everything a NavigationSim needs; each part validates itself."""

    families: tuple[str, ...] = ("low", "medium", "high", "curb")  # sampled per episode
    perception: str = "ground_truth"  # "lidar" or "ground_truth"
    physics: str = "pybullet"  # "pybullet" (evaluation) or "kinematic" (the fast world)
    # How an episode's task is drawn when none is given: "uniform" (sample_task: any start and
    # goal on stable ground) or "benchmark" (a hazard line or a clear one, half and half, drawn
    # as the benchmark draws them: eval.tasks.benchmark_task, the oracle solving every hazard).
    tasks: str = "uniform"
    terrain: TerrainParams = field(default_factory=TerrainParams)
    husky: HuskyParams = field(default_factory=HuskyParams)
    lidar: LidarParams = field(default_factory=LidarParams)
    task: TaskParams = field(default_factory=TaskParams)
    obstacles: ObstacleParams = field(default_factory=ObstacleParams)
    costmap: dict[str, Any] = field(default_factory=dict)  # keys of core.param_fields()

    def __post_init__(self) -> None:
        families = (self.families,) if isinstance(self.families, str) else tuple(self.families)
        bad = [f for f in families if f not in FAMILIES]
        if not families or bad:
            raise ValueError(f"families must be a non-empty subset of {FAMILIES}, got {families}")
        object.__setattr__(self, "families", families)
        if self.physics not in PHYSICS:
            raise ValueError(f"physics must be one of {PHYSICS}, got {self.physics!r}")
        if self.tasks not in TASK_DRAWS:
            raise ValueError(f"tasks must be one of {TASK_DRAWS}, got {self.tasks!r}")


@dataclass
class MovingObstacle:
    body: int
    centre: np.ndarray  # [m] the crossing point on the start-goal line
    direction: np.ndarray  # unit, across the line
    speed: float  # [m/s]
    sweep: float  # [m]
    offset: float  # [m] current signed distance from the centre along `direction`

    @property
    def position(self) -> np.ndarray:
        return self.centre + self.offset * self.direction


@dataclass(frozen=True)
class StepResult:
    state: HuskyState
    frame: Any  # core.TerrainFrame (None when perception is off)
    outcome: Outcome
    cause: str
    d_goal: float  # [m]
    alpha_goal: float  # [rad] heading to goal direction
    alpha_relative: float  # [rad] at the start: from the goal direction to the robot
    command: tuple[float, float]  # the (v, omega) applied [m/s, rad/s]


class NavigationSim:
    """A Husky on a terrain, driven one control step at a time (see the module docstring)."""

    def __init__(self, config: SimConfig | None = None, perceive: bool = True) -> None:
        self.config = config or SimConfig()
        self.world: HuskyWorld | KinematicWorld = (
            KinematicWorld(self.config.husky)
            if self.config.physics == "kinematic"
            else HuskyWorld(self.config.husky)
        )
        self.perception = (
            Perception(
                self.world,
                self.config.perception,
                self.config.costmap,
                self.config.lidar,
                obstacles_in_maps=self.config.obstacles.in_true_maps,
            )
            if perceive
            else None
        )
        self.terrain: Terrain | None = None
        self.task: Task | None = None
        self.trajectory: Trajectory | None = None
        self.obstacles: list[MovingObstacle] = []
        self.last: StepResult | None = None
        self._rng = np.random.default_rng(0)
        self._detector: OutcomeDetector | None = None
        # [m] the episode's closest approach so far of the robot's centre to an obstacle's surface
        self.obstacle_gap = math.inf
        # [s] when the commands last became (0, 0) (None: the last one was not): how long the
        # robot had been told to stand when the episode ended.
        self._standing_since: float | None = None

    @property
    def outcome(self) -> Outcome:
        """How the episode stands after the latest step."""
        return self.last.outcome if self.last is not None else Outcome.RUNNING

    @property
    def cause(self) -> str:
        """Why it ended ("" while running)."""
        return self.last.cause if self.last is not None else ""

    @property
    def done(self) -> bool:
        return self.outcome is not Outcome.RUNNING

    # ---- episodes -----------------------------------------------------------------------------
    def reset(
        self,
        rng: np.random.Generator,
        family: str | None = None,
        terrain: Terrain | None = None,
        task: Task | None = None,
    ) -> StepResult:
        """A new episode. The terrain is `terrain`, or a fresh one of `family` (default: drawn
        from the config's families); the task is `task`, or drawn on it as `config.tasks`
        says. All draws use `rng`."""
        self._rng = rng
        given = terrain
        if terrain is None:
            family = family or self.config.families[int(rng.integers(len(self.config.families)))]
            terrain = Terrain.generate(family, int(rng.integers(2**31)), self.config.terrain)
        if task is None and self.config.tasks == "benchmark":
            terrain, task = self._benchmark_task(rng, terrain, redraw=given is None)
        self.terrain = terrain
        self.task = task or sample_task(terrain, rng, self.config.task)
        state = self.world.reset(terrain, *self.task.start, self.task.start_yaw)
        self.obstacles = self._place_obstacles(rng)
        self.obstacle_gap = math.inf
        self._standing_since = None
        if self.perception is not None:
            self.perception.reset()
        self.trajectory = Trajectory(self.task.goal)
        self._detector = OutcomeDetector(terrain, self.task.goal, self.config.task)
        return self._observe(state, (0.0, 0.0))

    def _benchmark_task(
        self, rng: np.random.Generator, terrain: Terrain, redraw: bool
    ) -> tuple[Terrain, Task]:
        """A hazard task or a clear one (even odds) on `terrain`, the benchmark's way; a drawn
        terrain without one is drawn again (at most 20 times), a given one is an error."""
        hazard = bool(rng.random() < 0.5)
        for _ in range(20):
            try:
                return terrain, benchmark_task(terrain, rng, hazard, self.config.task).task
            except NoTask:
                if not redraw:
                    raise
                family = terrain.family
                terrain = Terrain.generate(family, int(rng.integers(2**31)), self.config.terrain)
        raise RuntimeError(f"no {terrain.family} terrain with a benchmark task in 20 draws")

    def step(self, v: float, omega: float) -> StepResult:
        """Applies (v, omega) [m/s, rad/s] for one control period."""
        if self.task is None:
            raise RuntimeError("reset() before step()")
        if self.done:
            raise RuntimeError(f"the episode has ended ({self.outcome.value}); reset() first")
        command = self.world.command(v, omega)
        self._move_obstacles(1.0 / self.config.husky.control_hz)
        state = self.world.step()
        return self._observe(state, command)

    def _observe(self, state: HuskyState, command: tuple[float, float]) -> StepResult:
        assert self.task is not None and self.trajectory is not None and self._detector
        self.trajectory.record(state)
        if command != (0.0, 0.0) or len(self.trajectory) == 1:
            self._standing_since = None
        elif self._standing_since is None:  # told to stand from the start of this period
            self._standing_since = state.t - 1.0 / self.config.husky.control_hz
        if self.obstacles:
            gaps = np.hypot(*(self.obstacle_positions() - (state.x, state.y)).T)
            self.obstacle_gap = min(
                self.obstacle_gap, float(gaps.min()) - self.config.obstacles.radius
            )
        outcome, cause = (
            self._detector.update(state, self._contact_names())
            if len(self.trajectory) > 1  # the reset pose is not judged: it has not moved yet
            else (Outcome.RUNNING, "")
        )
        frame = self.perception.update(state, self._rng) if self.perception else None
        start, goal = self.task.start, self.task.goal
        moved = (state.x - start[0], state.y - start[1])
        alpha_relative = (
            0.0
            if math.hypot(*moved) < 1e-6
            else float(
                wrap_angle(
                    math.atan2(moved[1], moved[0])
                    - math.atan2(goal[1] - start[1], goal[0] - start[0])
                )
            )
        )
        self.last = StepResult(
            state=state,
            frame=frame,
            outcome=outcome,
            cause=cause,
            d_goal=math.dist((state.x, state.y), goal),
            alpha_goal=float(goal_angle(state.x, state.y, state.yaw, goal)),
            alpha_relative=alpha_relative,
            command=command,
        )
        return self.last

    def _contact_names(self) -> list[str]:
        """What counts as a collision now: the terrain under or against the chassis (a wheel on
        the ground is no collision), and any part of the robot on an obstacle."""
        terrain, touched = self.world.collisions()
        names = ["terrain"] if terrain else []
        names += [f"obstacle {i}" for i, o in enumerate(self.obstacles) if o.body in touched]
        return names

    def metrics(self) -> dict[str, Any]:
        """The episode's metrics (metrics.episode_metrics) plus its terrain and task."""
        if self.trajectory is None or self.task is None or self.terrain is None:
            raise RuntimeError("no episode yet")
        m = episode_metrics(self.trajectory, self.task.start, self.outcome.value, self.cause)
        m.update(
            family=self.terrain.family,
            terrain_seed=self.terrain.seed,
            elevation_gain_m=self.terrain.elevation_gain,
        )
        if self.obstacles:  # how close the moving obstacles came (the robot's centre to a surface)
            m["obstacle_gap_m"] = self.obstacle_gap
        if self.last is not None:  # what the robot was told when the episode ended
            m["final_v_cmd"], m["final_omega_cmd"] = self.last.command
            m["standing_s"] = (
                0.0 if self._standing_since is None else self.last.state.t - self._standing_since
            )
        return m

    # ---- moving obstacles -----------------------------------------------------------------------
    def _place_obstacles(self, rng: np.random.Generator) -> list[MovingObstacle]:
        p = self.config.obstacles
        assert self.task is not None
        start, goal = np.asarray(self.task.start), np.asarray(self.task.goal)
        line = (goal - start) / max(np.linalg.norm(goal - start), 1e-9)
        across = np.array([-line[1], line[0]])
        out = []
        for _ in range(p.count):
            centre = start + rng.uniform(0.3, 0.85) * (goal - start)
            offset = rng.uniform(-p.sweep, p.sweep)
            speed = rng.uniform(p.min_speed, p.max_speed) * rng.choice([-1.0, 1.0])
            position = centre + offset * across
            body = self.world.add_obstacle(*position, p.radius, p.height)
            out.append(MovingObstacle(body, centre, across, float(speed), p.sweep, float(offset)))
        return out

    def _move_obstacles(self, dt: float) -> None:
        for o in self.obstacles:
            o.offset += o.speed * dt
            if abs(o.offset) > o.sweep:  # walk back
                o.offset = math.copysign(o.sweep, o.offset)
                o.speed = -o.speed
            self.world.move_obstacle(o.body, *o.position)

    def obstacle_positions(self) -> np.ndarray:
        """(M, 2) [m] where the moving obstacles are now."""
        return np.array([o.position for o in self.obstacles]).reshape(-1, 2)

    def close(self) -> None:
        self.world.close()


def families_arg(value: str | Sequence[str]) -> tuple[str, ...]:
    """'low,high' or ['low', 'high'] -> ('low', 'high'); 'all' -> the paper's four."""
    if isinstance(value, str):
        value = FAMILIES[:4] if value == "all" else [v.strip() for v in value.split(",") if v]
    return tuple(value)
