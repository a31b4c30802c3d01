"""The benchmark's sanity anchors: what a result means is measured against them, they are not
methods anyone would deploy.

- ``straight_line`` drives the straight start-goal line, blind to the terrain: it should arrive
  in no hazard task (by construction of the subsets) and in nearly every clear one;
- ``oracle`` drives the least-cost path on the TRUE terrain (`eval.tasks.oracle_path`): it
  should arrive nearly everywhere, showing that the hazard tasks are solvable.

Both follow their path with the same pure-pursuit follower (`PathFollower`), so what tells them
apart is the path alone.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, ClassVar

import numpy as np

from terp_training.eval.base import Method
from terp_training.eval.tasks import OracleParams, oracle_costs, oracle_path
from terp_training.params import Params, param
from terp_training.sim.metrics import wrap_angle


@dataclass(frozen=True)
class FollowerParams(Params):
    speed: float = param(0.5, "m/s", 0.05, 3.0, "forward speed")
    lookahead: float = param(0.8, "m", 0.1, 5.0, "pure-pursuit carrot distance along the path")
    max_omega: float = param(0.6, "rad/s", 0.05, 6.0, "yaw-rate limit")
    turn_in_place: float = param(60.0, "deg", 5.0, 180.0, "carrot further off the heading: turn")


class PathFollower:
    """Pure pursuit along a polyline: the carrot is the path point `lookahead` metres past the
    path point nearest the robot (never behind the last one reached). The polyline is resampled
    every `SPACING` metres, so "nearest" is nearest on the path, not among its corners."""

    SPACING = 0.05  # m

    def __init__(self, path: np.ndarray, params: FollowerParams | None = None) -> None:
        path = np.asarray(path, dtype=float)
        if path.ndim != 2 or path.shape[1] != 2 or len(path) < 2:
            raise ValueError(f"a path needs >= 2 points of (x, y), got shape {path.shape}")
        self.p = params or FollowerParams()
        corners = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
        self.s = np.linspace(0.0, corners[-1], max(2, math.ceil(corners[-1] / self.SPACING) + 1))
        self.path = np.column_stack(
            [np.interp(self.s, corners, path[:, 0]), np.interp(self.s, corners, path[:, 1])]
        )  # resampled; self.s is the arc length at each point
        self.reached = 0.0  # arc length of the nearest point so far

    def carrot(self, x: float, y: float) -> np.ndarray:
        d = np.hypot(self.path[:, 0] - x, self.path[:, 1] - y)
        ahead = self.s >= self.reached - 1e-9
        nearest = int(np.argmin(np.where(ahead, d, np.inf)))
        # Only move on along the path (a loop back to an earlier point is not taken).
        window = self.s <= self.s[nearest] + 2 * self.p.lookahead
        nearest = int(np.argmin(np.where(ahead & window, d, np.inf)))
        self.reached = float(self.s[nearest])
        target = min(self.reached + self.p.lookahead, float(self.s[-1]))
        return np.array(
            [np.interp(target, self.s, self.path[:, 0]), np.interp(target, self.s, self.path[:, 1])]
        )

    def command(self, x: float, y: float, yaw: float) -> tuple[float, float]:
        cx, cy = self.carrot(x, y)
        alpha = float(wrap_angle(math.atan2(cy - y, cx - x) - yaw))
        p = self.p
        if abs(alpha) > math.radians(p.turn_in_place):
            return 0.0, math.copysign(p.max_omega, alpha)
        distance = max(math.hypot(cx - x, cy - y), 1e-6)
        omega = 2.0 * p.speed * math.sin(alpha) / distance  # the pure-pursuit curvature x v
        return p.speed, float(np.clip(omega, -p.max_omega, p.max_omega))


class StraightLine(Method):
    """Follows the straight start-goal line whatever lies on it."""

    key, label = "straight_line", "Straight-line driver (anchor)"
    anchor: ClassVar[bool] = True

    def __init__(self, params: dict[str, Any] | None = None) -> None:
        self.params = FollowerParams.from_dict(params)
        self.follower: PathFollower | None = None

    def configuration(self):
        return {"params": asdict(self.params)}

    def plan(self, sim) -> np.ndarray:
        return np.array([sim.task.start, sim.task.goal])

    def start(self, sim):
        self.follower = PathFollower(self.plan(sim), self.params)

    def act(self, sim, step):
        assert self.follower is not None, "start() first"
        s = step.state
        return self.follower.command(s.x, s.y, s.yaw)

    def snapshot(self):
        return {"path": self.follower.path} if self.follower is not None else {}


class Oracle(StraightLine):
    """Follows the least-cost path on the true terrain (it sees what no robot can). A task it has
    no path for (none reaches the benchmark: eval.tasks) is driven as a straight line."""

    key, label = "oracle", "Oracle on the true terrain (anchor)"

    def __init__(self, params: dict[str, Any] | None = None) -> None:
        super().__init__(params)
        self.oracle = OracleParams()

    def configuration(self):
        return {"params": asdict(self.params), "oracle": asdict(self.oracle)}

    def plan(self, sim) -> np.ndarray:
        costs = oracle_costs(sim.terrain, self.oracle)
        path = oracle_path(sim.terrain, sim.task.start, sim.task.goal, costs)
        return path if path is not None else super().plan(sim)
