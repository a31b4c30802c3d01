"""The benchmark's two settings, and the route of the `route` setting.

- ``local``: the paper's setting. Each method is given the final goal only, and sees the robot-
  centred window of its cost-map.
- ``route``: move_base's setting. move_base gives every local planner a global plan over a
  global costmap; here each method follows a route that the same code (`core.plan_route`, the
  planner core's `planRoute`) plans over the ground the method itself has seen, in its own
  cost: TERP's cost-map (the cost-map core's own memory of its frames), DWA's obstacle grid,
  the ego-graphs' slope cost. Nothing here knows which method it serves.

A `RouteFollower` keeps the method's memory (a `core.TerrainMemory`, the cost-map core's class)
unless the method's cost-map keeps one, and the core's `RouteTracker` (the TERP global planner's
inside move_base), which plans the route again every `route_period` and whenever the ground
ahead on it turns lethal, within the operating area (the terrain less the task's map margin).
It gives the local goal the way a plan gives one
(`core.plan_local_goal`: plan_lookahead along the route, or where it leaves the method's window
if sooner).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from terp_training import core

SETTINGS = ("local", "route")


class RouteFollower:
    """The route of one method over one episode. Call `reset()` at every episode start, then
    `remember()` (unless the cost-map keeps the memory) and `update()` every control step."""

    def __init__(self, params: dict[str, Any] | None = None, costmap_memory: bool = False) -> None:
        self.params = {**core.default_planner_params(), **(params or {})}
        defaults = core.default_params()
        self.resolution = float(defaults["resolution"])
        self.memory = (
            None
            if costmap_memory
            else core.TerrainMemory(self.resolution, float(defaults["memory_extent"]))
        )
        # When the route is planned again, and what is followed of it: the core's RouteTracker,
        # the one the TERP global planner keeps inside move_base.
        self.tracker = core.RouteTracker(self.params)
        self.points: np.ndarray | None = None

    @property
    def last(self) -> dict[str, Any]:
        """The newest planned route: ok, reaches_goal, message, cost, kept."""
        return self.tracker.last

    @property
    def routes(self) -> int:
        """Routes planned since the episode began."""
        return self.tracker.routes

    def reset(self) -> None:
        if self.memory is not None:
            self.memory.clear()
        self.tracker.reset()
        self.points = None

    def remember(self, sim, step, cost, lethal) -> None:
        """Writes this step's grids of the method (heading-aligned, the frame's cells) into
        its memory, with the frame's elevation and observed mask."""
        assert self.memory is not None, "the cost-map keeps this method's memory"
        f = step.frame
        self.memory.update(
            sim.perception.mapping(step.state),
            f.elevation,
            f.reference_z,
            np.asarray(cost, np.float32),
            np.asarray(lethal, bool),
            f.observed,
            (step.state.x, step.state.y),
        )

    def window(self, sim, step, goal) -> dict[str, Any]:
        """The remembered ground in the box of the robot and the goal, grown by route_margin,
        within the operating area (`operating_area()`) less inflation_radius: the route keeps
        the clearance from the area's edge that it keeps from a lethal cell."""
        box = list(core.route_box((step.state.x, step.state.y), goal, self.params))
        area = operating_area(sim)
        if area is not None:
            inside = float(self.params["inflation_radius"])
            box = [
                max(box[0], area[0] + inside),
                max(box[1], area[1] + inside),
                min(box[2], area[2] - inside),
                min(box[3], area[3] - inside),
            ]
        if self.memory is None:
            return sim.perception.costmap.memory_window(*box)
        return self.memory.window(*box)

    def update(self, sim, step, goal, tilt: bool = False) -> np.ndarray | None:
        """The route's points (N x 2) [m] after planning it again when it is due or blocked;
        None while no route could be planned (the method steers by the goal itself).
        `tilt`: plan with the tilt edge cost over the memory's elevation (TERP's own rule)."""
        w = self.window(sim, step, goal)
        # Towards the goal as far as the ground seen allows, then the goal itself
        # (routeToFollow); None while no route could be planned.
        self.points = self.tracker.update(
            w["cost"],
            w["lethal"],
            w["mapping"],
            (step.state.x, step.state.y),
            goal,
            step.state.t,
            w["elevation"],
            w["observed"],
            tilt,
        )
        return self.points

    def local_goal(self, sim, step, goal) -> tuple[float, float]:
        """Where the route leaves the method's window, or `plan_lookahead` along it if that
        comes first (the goal itself without a route): what TERP's planner takes of it."""
        if self.points is None:
            return goal
        n = sim.perception.n
        g = core.plan_local_goal(
            self.points,
            (step.state.x, step.state.y),
            sim.perception.mapping(step.state),
            n,
            n,
            float(self.params["plan_lookahead"]),
        )
        return goal if g is None else g


def operating_area(sim) -> tuple[float, float, float, float] | None:
    """(x_min, y_min, x_max, y_max) [m] where a route may run: the terrain less the task's map
    margin (beyond it the episode ends off the map), as a global costmap's bounds give it on a
    robot. None without a simulator (no bounds)."""
    terrain = getattr(sim, "terrain", None)
    if terrain is None:
        return None
    x0, x1, y0, y1 = terrain.extent
    edge = float(sim.config.task.map_margin)
    return (x0 + edge, y0 + edge, x1 - edge, y1 - edge)
