"""Navigation tasks: start and goal sampling, and episode outcomes with their causes."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from terp_training.params import Params, param
from terp_training.sim.terrain import Terrain
from terp_training.sim.world import HuskyState


class Outcome(StrEnum):
    RUNNING = "running"
    SUCCESS = "success"  # within goal_tolerance of the goal
    UNSTABLE = "unstable"  # |roll| or |pitch| above max_tilt (reduced stability)
    FLIPPED = "flipped"  # the body's up axis points below the horizon
    COLLISION = "collision"  # the chassis touched a curb, a ridge or an obstacle
    STUCK = "stuck"  # moved less than stuck_distance in stuck_time
    TIMEOUT = "timeout"  # time_limit passed
    OFF_MAP = "off_map"  # drove to the terrain's edge

    @property
    def robot_failed(self) -> bool:
        """Ended by the robot's failure (what the rewards penalise): not running, not a success
        and not a timeout, which truncates rather than ends the episode."""
        return self not in (Outcome.RUNNING, Outcome.SUCCESS, Outcome.TIMEOUT)


@dataclass(frozen=True)
class TaskParams(Params):
    min_goal_distance: float = param(15.0, "m", 0.5, 500.0, "start-goal distance, lowest")
    max_goal_distance: float = param(30.0, "m", 0.5, 500.0, "start-goal distance, highest")
    edge_margin: float = param(4.0, "m", 0.0, 100.0, "start/goal this far inside the edge")
    stable_slope: float = param(10.0, "deg", 0.0, 45.0, "steepest ground for start and goal")
    heading_noise: float = param(30.0, "deg", 0.0, 180.0, "start yaw: goal direction +- this")
    goal_tolerance: float = param(1.0, "m", 0.05, 10.0, "success radius (paper: 1 m)")
    max_tilt: float = param(30.0, "deg", 1.0, 89.0, "roll or pitch limit, both ways (authors: 30)")
    stuck_time: float = param(10.0, "s", 1.0, 600.0, "window of the stuck test")
    stuck_distance: float = param(0.3, "m", 0.0, 10.0, "less motion than this in the window")
    time_limit: float = param(120.0, "s", 1.0, 3600.0, "episode timeout")
    map_margin: float = param(0.5, "m", 0.0, 10.0, "off_map when closer than this to the edge")
    max_tries: int = param(200, "", 1, 1000000, "start draws before giving up")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.max_goal_distance < self.min_goal_distance:
            raise ValueError("TaskParams.max_goal_distance must be >= min_goal_distance")


@dataclass(frozen=True)
class Task:
    start: tuple[float, float]  # [m] world
    start_yaw: float  # [rad]
    goal: tuple[float, float]  # [m] world

    @property
    def distance(self) -> float:
        return math.dist(self.start, self.goal)


def sample_task(terrain: Terrain, rng: np.random.Generator, params: TaskParams) -> Task:
    """A start and a goal on stable ground, min..max_goal_distance apart, inside the margins.

    Both are drawn uniformly from `Terrain.stable_mask` (the goal among the stable samples at a
    valid distance from the start). Raises RuntimeError if `max_tries` starts find no goal.
    """
    mask = terrain.stable_mask(params.stable_slope, margin=params.edge_margin)
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        raise RuntimeError(
            f"no stable ground (slope <= {params.stable_slope} deg) on this {terrain.family} "
            "terrain"
        )
    xs = terrain.origin[0] + cols * terrain.resolution
    ys = terrain.origin[1] + rows * terrain.resolution
    for _ in range(params.max_tries):
        k = int(rng.integers(len(xs)))
        start = (float(xs[k]), float(ys[k]))
        d = np.hypot(xs - start[0], ys - start[1])
        ok = np.nonzero((d >= params.min_goal_distance) & (d <= params.max_goal_distance))[0]
        if len(ok) == 0:
            continue
        g = int(ok[rng.integers(len(ok))])
        goal = (float(xs[g]), float(ys[g]))
        bearing = math.atan2(goal[1] - start[1], goal[0] - start[0])
        yaw = bearing + math.radians(rng.uniform(-params.heading_noise, params.heading_noise))
        return Task(start, float(math.remainder(yaw, 2 * math.pi)), goal)
    raise RuntimeError(
        f"no start/goal pair {params.min_goal_distance}-{params.max_goal_distance} m apart on "
        f"stable ground after {params.max_tries} starts (terrain {terrain.family}, "
        f"{terrain.extent})"
    )


class OutcomeDetector:
    """Decides, once per control step, whether the episode goes on and why it ended.

    Checked in order (the first that holds wins): flipped, unstable, collision, off_map,
    success, stuck, timeout. A failure on the step that also reaches the goal is a failure.
    """

    def __init__(self, terrain: Terrain, goal: tuple[float, float], params: TaskParams) -> None:
        self.terrain = terrain
        self.goal = goal
        self.params = params
        self._history: deque[tuple[float, float, float]] = deque()  # (t, x, y)

    def update(self, state: HuskyState, chassis_contacts: list[str]) -> tuple[Outcome, str]:
        """`chassis_contacts`: names of what the chassis touches this step ("terrain",
        "obstacle 3", ...). Returns (outcome, cause)."""
        p = self.params
        roll, pitch = math.degrees(abs(state.roll)), math.degrees(abs(state.pitch))
        if state.up_z < 0.0:
            return Outcome.FLIPPED, f"up axis z = {state.up_z:.2f} (roll {roll:.0f} deg)"
        if roll > p.max_tilt or pitch > p.max_tilt:
            return Outcome.UNSTABLE, (
                f"roll {roll:.1f} deg, pitch {pitch:.1f} deg > {p.max_tilt:.0f} deg"
            )
        if chassis_contacts:
            return Outcome.COLLISION, "chassis touched " + ", ".join(chassis_contacts)
        if not bool(self.terrain.contains(state.x, state.y, margin=p.map_margin)):
            return Outcome.OFF_MAP, f"at ({state.x:.1f}, {state.y:.1f}) m, the terrain's edge"
        d_goal = math.dist((state.x, state.y), self.goal)
        if d_goal <= p.goal_tolerance:
            return Outcome.SUCCESS, f"{d_goal:.2f} m from the goal"
        # Keep the newest sample at least stuck_time old, and everything after it.
        self._history.append((state.t, state.x, state.y))
        while len(self._history) > 1 and self._history[1][0] <= state.t - p.stuck_time + 1e-9:
            self._history.popleft()
        t0, x0, y0 = self._history[0]
        if state.t - t0 >= p.stuck_time - 1e-9:
            # Stuck when every sample lies within stuck_distance of the oldest; the newest are
            # the likeliest to lie beyond it, so they are looked at first.
            far = any(
                math.dist((x0, y0), (x, y)) >= p.stuck_distance
                for _, x, y in reversed(self._history)
            )
            if not far:
                moved = max(math.dist((x0, y0), (x, y)) for _, x, y in self._history)
                return Outcome.STUCK, f"moved {moved:.2f} m in {p.stuck_time:.0f} s"
        if state.t >= p.time_limit:
            return Outcome.TIMEOUT, f"{state.t:.0f} s >= {p.time_limit:.0f} s"
        return Outcome.RUNNING, ""
