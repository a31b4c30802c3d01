"""The navigation methods of paper Sec. V-B, each behind one interface.

A `Method` says which cost-map its episodes need (`costmap`: settings of the C++ cost-map core,
e.g. the attention model) and turns every control step of a `NavigationSim` into (v, omega).

| key | method | where its algorithm lives |
|---|---|---|
| dwa | classic dynamic window | C++ `VelocityStage`, classic choice |
| ego_graph | Josef & Degani 2020 arcs | here (evaluation only) |
| ego_graph_plus | ego-graph + distance to goal | here (evaluation only) |
| attn_drl | the end-to-end Attn-DRL actor | TorchScript `models/attn_drl_actor.pt` |
| terp_no_attention | TERP, cost-map = E_N | C++ `LocalPlanner`, uniform mask |
| terp | TERP | C++ `LocalPlanner`, `models/attention.pt` |

and the benchmark's two anchors (`eval.anchors`): a straight-line driver and an oracle that
follows the least-cost path on the true terrain.

The ego-graph baselines are written here, in Python, because nothing deployed runs them: they
exist to be compared against; their input, the elevation gradient map G, comes from the C++
cost-map core like every method's. DWA and both TERP variants run the planner core that the
ROS plugins run.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import torch

from terp_training import core
from terp_training.envs.attn_drl import AttnDrlRewardParams, observation
from terp_training.envs.dwa_rl import laser_ring
from terp_training.eval.anchors import Oracle, StraightLine
from terp_training.eval.base import Method, file_fingerprint, goal_of
from terp_training.eval.route import RouteFollower
from terp_training.export.torchscript import load_torchscript
from terp_training.params import Params, param
from terp_training.paths import models_dir
from terp_training.sim.metrics import wrap_angle
from terp_training.sim.navigation import StepResult

MODELS = models_dir()
DRIVING = ("ok", "policy_fallback")  # VelocityStage statuses that come with a command


# ---- DWA ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DwaParams(Params):
    obstacle_height: float = param(
        0.5, "m", 0.05, 5.0, "cells this much above the robot's ground are obstacles"
    )


class Dwa(Method):
    """Classic DWA: the velocity stage's least-cost choice toward the goal. Cells higher than
    `obstacle_height` above the robot are obstacles (a height-window obstacle layer, as a
    3-D LiDAR feeds move_base); no terrain cost, no path. Nothing feasible: stop."""

    key, label = "dwa", "DWA"

    def __init__(self, params: dict[str, Any] | None = None, route: bool = False) -> None:
        self.params = DwaParams.from_dict(params)
        self.stage = core.VelocityStage({"terrain_scale": 0.0, "path_scale": 0.0})
        self.follower = RouteFollower() if route else None  # over its obstacle grid

    def configuration(self):
        return {"params": asdict(self.params), "setting": route_setting(self.follower)}

    def start(self, sim):
        if self.follower is not None:
            self.follower.reset()

    def act(self, sim, step):
        frame = step.frame
        lethal = np.nan_to_num(frame.elevation, nan=0.0) > self.params.obstacle_height
        cost = np.zeros_like(frame.cost_scaled)
        goal = goal_of(sim)
        if self.follower is not None:
            self.follower.remember(sim, step, cost, lethal)
            self.follower.update(sim, step, goal)
            goal = self.follower.local_goal(sim, step, goal)
        out = self.stage.compute(
            step.state.planar, cost, lethal, sim.perception.mapping(step.state), goal
        )
        return (out["v"], out["omega"]) if out["status"] in DRIVING else (0.0, 0.0)

    def snapshot(self):
        return route_snapshot(self.follower)


# ---- ego-graph --------------------------------------------------------------------------------
@dataclass(frozen=True)
class EgoGraphParams(Params):
    speed: float = param(0.5, "m/s", 0.05, 3.0, "forward speed of every arc")
    max_omega: float = param(0.4, "rad/s", 0.0, 6.0, "the sharpest arcs")
    arcs: int = param(21, "", 3, 201, "arcs, curvature evenly spaced (odd: one straight)")
    length: float = param(3.0, "m", 0.5, 9.0, "arc length (inside the map's reach)")
    step: float = param(0.25, "m", 0.05, 1.0, "spacing of the arc's scoring points")
    # 10: the most arrivals of 1, 3, 10, 30, 100 on validation episodes (make sweeps,
    # results/validation/sweeps/ego_graph.gradient_weight.md); 1 until 2026-12-16.
    gradient_weight: float = param(10.0, "1/m", 0.0, 1e6, "per metre x |G| along the arc")
    heading_weight: float = param(1.0, "1/rad", 0.0, 1e6, "|alpha_goal| at the arc's end")
    distance_weight: float = param(0.0, "1/m", 0.0, 1e6, "arc end to goal (ego-graph+ only)")


class EgoGraph(Method):
    """Josef & Degani (RA-L 2020): a fixed set of arcs in the robot frame, each scored by the
    cumulative elevation gradient along it (|G| of the cells it crosses times the spacing) and
    the goal heading at its end; the robot drives the best arc for one step and re-plans. An
    arc leaving the map is not a candidate; when none is left the robot turns in place."""

    key, label = "ego_graph", "Ego-graph"
    default_params: ClassVar[dict[str, Any]] = {}

    def __init__(self, params: dict[str, Any] | None = None, route: bool = False) -> None:
        self.params = EgoGraphParams.from_dict({**self.default_params, **(params or {})})
        self.follower = RouteFollower() if route else None  # over its slope cost
        p = self.params
        self.curvatures = np.linspace(-1.0, 1.0, p.arcs) * p.max_omega / p.speed
        s = np.arange(1, round(p.length / p.step) + 1) * p.step  # (m,) arc length
        k = self.curvatures[:, None]
        straight = np.abs(k) < 1e-9
        radius_k = np.where(straight, 1.0, k)  # k, or 1 where the arc is straight (no division)
        self.ahead = np.where(straight, s, np.sin(k * s) / radius_k)
        self.left = np.where(straight, 0.0, (1 - np.cos(k * s)) / radius_k)
        self.end_yaw = self.curvatures * p.length  # heading change along each arc [rad]
        self.last: dict[str, Any] = {}

    def configuration(self):
        return {"params": asdict(self.params), "setting": route_setting(self.follower)}

    def start(self, sim):
        if self.follower is not None:
            self.follower.reset()

    def scores(self, step: StepResult, goal: tuple[float, float], n: int, res: float):
        """(costs (arcs,), inf off the map; arc points in the world (arcs, m, 2))."""
        p = self.params
        s = step.state
        # heading-aligned grid: row = n/2 - ahead / res, col = n/2 - left / res
        rows = np.rint(n / 2 - self.ahead / res).astype(int)
        cols = np.rint(n / 2 - self.left / res).astype(int)
        inside = np.all((rows >= 0) & (rows < n) & (cols >= 0) & (cols < n), axis=1)
        g = np.abs(np.nan_to_num(step.frame.gradient, nan=0.0))
        gradient = g[np.clip(rows, 0, n - 1), np.clip(cols, 0, n - 1)].sum(axis=1) * p.step
        c, si = math.cos(s.yaw), math.sin(s.yaw)
        world = np.stack(
            [s.x + c * self.ahead - si * self.left, s.y + si * self.ahead + c * self.left], -1
        )
        end = world[:, -1]
        to_goal = np.arctan2(goal[1] - end[:, 1], goal[0] - end[:, 0])
        heading = np.abs(wrap_angle(to_goal - (s.yaw + self.end_yaw)))
        distance = np.hypot(goal[0] - end[:, 0], goal[1] - end[:, 1])
        cost = (
            p.gradient_weight * gradient + p.heading_weight * heading + p.distance_weight * distance
        )
        return np.where(inside, cost, np.inf), world

    def act(self, sim, step):
        p = self.params
        assert sim.perception is not None
        goal = goal_of(sim)
        if self.follower is not None:
            # Its own cost per metre, as it scores an arc: gradient_weight x |G|, on C's scale.
            g = np.abs(np.nan_to_num(step.frame.gradient, nan=0.0))
            slope = np.minimum(p.gradient_weight * g, 100.0)
            self.follower.remember(sim, step, slope, np.zeros(slope.shape, bool))
            self.follower.update(sim, step, goal)
            goal = self.follower.local_goal(sim, step, goal)
        cost, world = self.scores(step, goal, sim.perception.n, sim.perception.resolution)
        if not np.isfinite(cost).any():
            self.last = {}
            return 0.0, math.copysign(p.max_omega, step.alpha_goal)
        best = int(np.argmin(cost))
        self.last = {"arcs": world, "path": world[best]}
        return p.speed, float(self.curvatures[best] * p.speed)

    def snapshot(self):
        return {**self.last, **route_snapshot(self.follower)}


class EgoGraphPlus(EgoGraph):
    """Ego-graph plus a distance-to-goal term (the paper's ego-graph+)."""

    key, label = "ego_graph_plus", "Ego-graph+"
    # 0.25 per metre: the most arrivals of 0.25, 0.5, 1, 2 on validation episodes (make sweeps,
    # results/validation/sweeps/ego_graph_plus.distance_weight.md); 0.5 until 2026-12-16.
    default_params: ClassVar[dict[str, Any]] = {"distance_weight": 0.25}


# ---- end-to-end Attn-DRL ----------------------------------------------------------------------
class AttnDrl(Method):
    """The trained DDPG actor's velocities, directly (no planner)."""

    key, label = "attn_drl", "End-to-end Attn-DRL"

    def __init__(self, model: str | Path | None = None) -> None:
        self.path = Path(model) if model else MODELS / "attn_drl_actor.pt"
        if not self.path.exists():
            raise FileNotFoundError(f"no Attn-DRL actor at {self.path} (terp-export attn-drl)")
        self.actor = load_torchscript(self.path)
        self.scaling = AttnDrlRewardParams()

    def configuration(self):
        return {"actor": file_fingerprint(self.path)}

    def act(self, sim, step):
        obs = observation(step)
        with torch.inference_mode():
            a = self.actor(
                torch.from_numpy(obs["elevation"][None]), torch.from_numpy(obs["vector"][None])
            )[0].numpy()
        return self.scaling.action_to_command(a)


# ---- the route setting (eval.route) ------------------------------------------------------------
def route_setting(follower: RouteFollower | None) -> str:
    return "local" if follower is None else "route"


def route_snapshot(follower: RouteFollower | None) -> dict[str, Any]:
    """The route for figures ("route": N x 2 world points), if the method follows one."""
    if follower is None or follower.points is None:
        return {}
    return {"route": follower.points}


# ---- TERP ---------------------------------------------------------------------------------------
def velocity_policy_file(name: str | Path | None) -> str | None:
    """The DWA-RL policy file TERP's velocity stage loads: "shipped" or None ->
    models/dwa_rl_policy.pt, "classic" -> None (the classic DWA choice), else the path."""
    if name is None or str(name) == "shipped":
        name = MODELS / "dwa_rl_policy.pt"
    if str(name) == "classic":
        return None
    if not Path(name).exists():
        raise FileNotFoundError(f"no DWA-RL policy at {name}")
    return str(name)


class Terp(Method):
    """The TERP planner core (least-cost waypoint on the exploration arc by Dijkstra, adaptive
    radius, velocity stage) on the attention-weighted cost-map of the C++ cost-map core.

    `attention`: a TorchScript attention model, or "uniform" (TERP without attention);
    `velocity_policy`: a DWA-RL TorchScript policy, "shipped" (models/dwa_rl_policy.pt, also for
    None) or "classic" (the classic DWA choice); `laser`: feed the velocity stage obstacle frames
    from the DWA-RL env's planar laser ring, one per control step, as the ROS nodes do from a
    LaserScan (the benchmark's episodes have no moving obstacles, so it runs without)."""

    key, label = "terp", "TERP"

    def __init__(
        self,
        attention: str | Path | None = None,
        velocity_policy: str | Path | None = None,
        params: dict[str, Any] | None = None,
        laser: bool = True,
        route: bool = False,
    ) -> None:
        self.attention = str(attention or MODELS / "attention.pt")
        if self.attention != "uniform" and not Path(self.attention).exists():
            raise FileNotFoundError(f"no attention model at {self.attention}")
        self.velocity_policy = velocity_policy_file(velocity_policy)
        self.params = dict(params or {})
        self.laser = laser
        defaults = {f["name"]: f["default"] for f in core.planner_param_fields()}
        self.frames: deque[np.ndarray] = deque(
            maxlen=int(self.params.get("obstacle_frames", defaults["obstacle_frames"]))
        )
        self.planner: core.LocalPlanner | None = None
        self.version = 0
        self.last: dict[str, Any] = {}
        # Over its cost-map's own memory, with its tilt rule (the waypoint search's).
        self.follower = RouteFollower(self.params, costmap_memory=True) if route else None
        self.following = False  # the planner follows the route (else the goal itself)

    # The cost-map core's defaults are what TERP runs with everywhere (min_cost_span 1,
    # slope_weight 3, max_step 0.13, max_face 0.15: docs/costmap.md says how each was decided on
    # validation runs); only the attention model is the method's own.
    def costmap(self):
        return {"attention_model": self.attention}

    def configuration(self):
        policy = self.velocity_policy
        config = {
            "planner": self.params,
            "velocity_policy": file_fingerprint(policy) if policy else "classic",
        }
        return config | {"laser": self.laser, "setting": route_setting(self.follower)}

    def start(self, sim):
        self.planner = core.LocalPlanner(self.params, self.velocity_policy)
        self.planner.set_goal(goal_of(sim))
        self.following = False
        if self.follower is not None:
            self.follower.reset()
        self.version = 0
        self.frames.clear()

    def act(self, sim, step):
        assert self.planner is not None, "start() first"
        frame = step.frame
        self.version += 1  # a new cost-map every control step
        if self.laser:
            _, points = laser_ring(sim.perception.lidar)
            self.frames.appendleft(points)
        if self.follower is not None:
            route = self.follower.update(sim, step, goal_of(sim), tilt=True)
            if route is not None:
                self.planner.set_plan(route)  # the same end: keeps its history
                self.following = True
            elif self.following:
                self.planner.set_goal(goal_of(sim))
                self.following = False
        out = self.planner.compute_velocity(
            frame.cost_scaled,
            frame.lethal,
            sim.perception.mapping(step.state),
            self.version,
            step.state.planar,
            obstacles=list(self.frames),
            elevation=frame.elevation,
            observed=frame.observed,
        )
        self.last = out
        return out["v"], out["omega"]

    def snapshot(self):
        keep = ("waypoint", "path", "status", "r_explore")
        return {**{k: self.last[k] for k in keep if k in self.last},
                **route_snapshot(self.follower)}  # fmt: skip


class TerpNoAttention(Terp):
    """TERP with a uniform attention mask: the cost-map is E_N (paper's ablation)."""

    key, label = "terp_no_attention", "TERP without attention"

    def __init__(self, velocity_policy=None, params=None, laser: bool = True, route=False) -> None:
        super().__init__("uniform", velocity_policy, params, laser, route)

    def fixed_costmap(self):
        return {"attention_model": "uniform"}


# The six methods of the paper's Table I, then the anchors (eval.anchors).
TABLE_METHODS: tuple[type[Method], ...] = (
    Dwa, EgoGraph, EgoGraphPlus, AttnDrl, TerpNoAttention, Terp
)  # fmt: skip
ANCHORS: tuple[type[Method], ...] = (StraightLine, Oracle)
# The methods that follow a route in the route setting (eval.route). The end-to-end Attn-DRL
# actor takes the final goal's distance and heading in its observation and plans nothing, and
# the anchors are the same in both settings.
ROUTED = ("dwa", "ego_graph", "ego_graph_plus", "terp_no_attention", "terp")
METHODS: dict[str, type[Method]] = {m.key: m for m in (*TABLE_METHODS, *ANCHORS)}


def make_method(key: str, **kwargs: Any) -> Method:
    if key not in METHODS:
        raise KeyError(f"unknown method {key!r}; known: {', '.join(METHODS)}")
    return METHODS[key](**kwargs)
