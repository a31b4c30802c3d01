"""``TerpDwaRL-v0``: the DWA-RL velocity-stage env (Patel et al., ICRA 2021) on TERP's cores.

Each control step the C++ planner core (``VelocityStage``) samples the dynamic window
(K x K = 144 pairs), rolls every pair out, scores it against the k = 10 newest obstacle frames,
the waypoint, the path and the terrain cost-map, and sorts the rows by total cost: that matrix
is the observation, (K*K, k, 5) float32 = (v, omega, obstacle proximity, goal cost / max,
predicted proximity to the obstacles moving as estimated from the frames; see the core's
``DwaRlObservation``).
The action is Discrete(K*K), an index into the sorted rows, so every command is dynamically
feasible by construction. The env executes what the deployed stage would: the core's
``executed_row`` replaces a row that collides with the newest obstacle frame (or enters lethal
terrain) by the classic choice, and stops the robot when no row is feasible; ``info["executed"]``
is that row (-1: stop). The classic DWA choice of the same core is in ``info["classic"]``.

Scene: moving cylinders walk back and forth across the start-goal line (`ObstacleParams`);
obstacle frames come from a horizontal 2-D laser ring (180 beams, 8 m); the path is the
straight start-goal line, and the terrain cost-map is the core's, from ground truth.

Reward (authors' code, docs/sources.md; the proximity term's shape is our choice):
  progress_weight * (d_goal_prev - d_goal) + moving_bonus if v > 0.05 m/s
  - proximity_weight * sum over beams of max(0, 1 - range / proximity_range)
  - collision_penalty on touching an obstacle (other failures: - failure_penalty)
  + arrival_bonus within the goal tolerance. A timeout truncates.

Privileged teacher (`teacher` settings, training and cards only): ``info["teacher"]`` is the row a
planner would pick that knows every obstacle's true velocity: the window's samples rolled out by
the same core over a longer horizon, each obstacle moved along its current velocity, and the
first feasible row (in the stage's cost order) that keeps `margin` between the robot's centre
and every obstacle's surface, else the row with the most clearance; ``info["teacher_safe"]``
flags every feasible row that keeps the margin. No deployed component has this knowledge; it is
the label source for learning to anticipate from the observation.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from terp_training import core
from terp_training.envs.common import SimEnv, termination
from terp_training.params import Params, param
from terp_training.sim.navigation import ObstacleParams, SimConfig, StepResult
from terp_training.sim.task import Outcome, TaskParams


@dataclass(frozen=True)
class DwaRlRewardParams(Params):
    progress_weight: float = param(200.0, "1/m", 0.0, 1e6, "per metre of progress")
    moving_bonus: float = param(5.0, "", 0.0, 1e6, "when v > 0.05 m/s")
    collision_penalty: float = param(2000.0, "", 0.0, 1e6, "on touching an obstacle")
    failure_penalty: float = param(500.0, "", 0.0, 1e6, "on any other failure")
    arrival_bonus: float = param(500.0, "", 0.0, 1e6, "on reaching the goal")
    proximity_weight: float = param(1.0, "", 0.0, 1e6, "per beam, at zero range")
    proximity_range: float = param(1.0, "m", 0.01, 10.0, "beams shorter than this cost")


@dataclass(frozen=True)
class DwaRlTeacherParams(Params):
    horizon: float = param(3.0, "s", 0.1, 10.0, "rollout horizon of the teacher's prediction")
    margin: float = param(0.7, "m", 0.0, 5.0, "clearance kept, robot centre to obstacle surface")


DEFAULT_CONFIG = SimConfig(
    families=("flat",),
    task=TaskParams(
        min_goal_distance=8.0, max_goal_distance=14.0, time_limit=60.0, goal_tolerance=0.5
    ),
    obstacles=ObstacleParams(count=4),
)  # the cost-map core's defaults, TERP's (min_cost_span keeps millimetre bumps from turning lethal)
LASER_BEAMS = 180
LASER_RANGE = 8.0  # m
# [m] above base_footprint, over the chassis (its collision box reaches 0.42 m). At 0.35 m the
# ring started inside the box: 44-112 of the 180 rays hit the robot and were dropped, and whole
# scans came back empty with obstacles around.
LASER_HEIGHT = 0.5


LASER_RANGE_MIN = 0.05  # [m] the ring's LaserScan range_min: nearer returns are not trusted


def laser_ring_ranges(lidar) -> np.ndarray:
    """The beams' ranges [m] of the planar laser ring on `lidar` (a sim Vlp16): Vlp16.planar_scan
    at LASER_BEAMS, LASER_HEIGHT, LASER_RANGE, LASER_RANGE where nothing was hit. The sim bridge
    publishes them as a LaserScan."""
    ranges, _ = lidar.planar_scan(LASER_BEAMS, LASER_HEIGHT, LASER_RANGE)
    return ranges


def laser_ring(lidar) -> tuple[np.ndarray, np.ndarray]:
    """The planar laser ring the DWA-RL policy sees obstacles with, on `lidar` (a sim Vlp16): its
    beams' ranges [m] (laser_ring_ranges) and its hit points (N, 2) [m, world].

    The points are what the planner's ROS adapters make of the LaserScan the sim bridge publishes
    from these ranges: the core's laser_scan_points on the float32 ranges and angles a LaserScan
    carries, placed by the ring's level frame (LASER_HEIGHT up the body, heading with it). So the
    benchmark's obstacle frames are a robot's, to the last bit."""
    ranges = laser_ring_ranges(lidar)
    pos, rot = lidar.world.base_footprint()
    yaw = math.atan2(rot[1, 0], rot[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    level = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    f32 = lambda x: float(np.float32(x))  # noqa: E731 - a LaserScan's float32 fields
    points = core.laser_scan_points(
        np.where(ranges >= LASER_RANGE, np.inf, ranges),
        angle_min=0.0,
        angle_increment=f32(2 * math.pi / LASER_BEAMS),
        range_min=f32(LASER_RANGE_MIN),
        range_max=f32(LASER_RANGE),
        position=pos + rot @ np.array([0.0, 0.0, LASER_HEIGHT]),
        rotation=level,
        max_range=LASER_RANGE,
    )
    return ranges, points


class TerpDwaRlEnv(SimEnv):
    """See the module docstring. `velocity` overrides the core's VelocityParams (e.g.
    {"v_samples": 6}); `sim` overrides SimConfig settings like TerpAttnDrlEnv's; `teacher`
    (DwaRlTeacherParams overrides, {} for the defaults) adds ``info["teacher"]``."""

    def __init__(
        self,
        families: str | tuple[str, ...] | None = None,
        sim: dict[str, Any] | None = None,
        reward: dict[str, Any] | None = None,
        velocity: dict[str, Any] | None = None,
        config: SimConfig | None = None,
        teacher: dict[str, Any] | None = None,
    ) -> None:
        self.reward_params = DwaRlRewardParams.from_dict(reward)
        self.teacher_params = None if teacher is None else DwaRlTeacherParams.from_dict(teacher)
        super().__init__(DEFAULT_CONFIG, families, sim, config)
        velocity = dict(velocity or {})
        velocity.setdefault("control_period", 1.0 / self.config.husky.control_hz)
        velocity.setdefault("frame_period", 1.0 / self.config.husky.control_hz)  # one per step
        self.stage = core.VelocityStage(velocity)  # classic DWA policy: gives info["classic"]
        self.teacher_stage = None  # the same window rolled out further (the teacher's)
        if self.teacher_params is not None:
            longer = velocity | {"sim_time": self.teacher_params.horizon}
            self.teacher_stage = core.VelocityStage(longer)
        defaults = {f["name"]: f["default"] for f in core.planner_param_fields()}
        self.rollout_dt = float(velocity.get("sim_dt", defaults["sim_dt"]))  # [s]
        k_v = int(velocity.get("v_samples", defaults["v_samples"]))
        k_w = int(velocity.get("omega_samples", defaults["omega_samples"]))
        self.frames_kept = int(velocity.get("obstacle_frames", defaults["obstacle_frames"]))
        # (v, omega) within the robot's limits; both costs are divided by their maximum.
        self.observation_space = gym.spaces.Box(
            -100.0, 100.0, (k_v * k_w, self.frames_kept, core.OBSERVATION_FEATURES), np.float32
        )
        self.action_space = gym.spaces.Discrete(k_v * k_w)
        self._frames: deque[np.ndarray] = deque(maxlen=self.frames_kept)
        self._window: dict[str, Any] | None = None
        self._ranges = np.full(LASER_BEAMS, LASER_RANGE)

    # ---- Gymnasium API -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        first = self._reset_sim(seed, options)
        self._frames.clear()
        self._sense()
        self._window = self._evaluate(first)
        return self._observation(), self._info()

    def step(self, action):
        if self._last is None or self._window is None:
            raise RuntimeError("reset() before step()")
        if not self.action_space.contains(int(action)):
            raise ValueError(f"action must be in [0, {self.action_space.n}), got {action}")
        executed = core.executed_row(self._window["feasible"], int(action))
        if executed < 0:  # nothing feasible: the stage's stop command
            v, omega = 0.0, 0.0
        else:
            sample = int(self._window["order"][executed])
            v, omega = (float(x) for x in self._window["samples"][sample])
        previous = self._last
        self._last = self.sim.step(v, omega)
        self._sense()
        reward = self.reward(previous, self._last)
        terminated, truncated = termination(self._last.outcome)
        info_extra: dict[str, Any] = {"v": v, "omega": omega, "executed": executed}
        if terminated or truncated:
            info_extra["metrics"] = self.sim.metrics()
        else:
            self._window = self._evaluate(self._last)
        info = self._info(current=not (terminated or truncated)) | info_extra
        return self._observation(), reward, terminated, truncated, info

    def action_masks(self) -> np.ndarray:
        """The rows the policy may take now (MaskablePPO asks before each step): the feasible
        ones, as the planner's bestFeasibleRow masks them; all rows when none is (every action is
        then the stage's stop)."""
        if self._window is None:
            raise RuntimeError("reset() before action_masks()")
        feasible = np.asarray(self._window["feasible"], dtype=bool)
        return feasible if feasible.any() else np.ones_like(feasible)

    # ---- pieces --------------------------------------------------------------------------------
    def _sense(self) -> None:
        ranges, points = laser_ring(self.sim.perception.lidar)  # type: ignore[union-attr]
        self._ranges = ranges
        self._frames.appendleft(points)

    def _evaluate(self, step: StepResult) -> dict[str, Any]:
        """The core's dynamic window at this step (observation, order, samples, classic)."""
        assert self.sim.task is not None and self.sim.perception is not None
        frame = step.frame
        mapping = self.sim.perception.mapping(step.state)
        start, goal = np.asarray(self.sim.task.start), np.asarray(self.sim.task.goal)
        path = start + np.linspace(0.0, 1.0, 50)[:, None] * (goal - start)
        return self.stage.compute(
            step.state.planar,
            frame.cost_scaled,
            frame.lethal,
            mapping,
            tuple(goal),
            path,
            list(self._frames),
        )

    def reward(self, previous: StepResult, current: StepResult) -> float:
        p = self.reward_params
        r = p.progress_weight * (previous.d_goal - current.d_goal)
        if current.state.v > 0.05:
            r += p.moving_bonus
        r -= p.proximity_weight * float(
            np.clip(1.0 - self._ranges / p.proximity_range, 0.0, None).sum()
        )
        if current.outcome is Outcome.SUCCESS:
            r += p.arrival_bonus
        elif current.outcome is Outcome.COLLISION and "obstacle" in current.cause:
            r -= p.collision_penalty
        elif current.outcome.robot_failed:
            r -= p.failure_penalty
        return float(r)

    def teacher_choice(self) -> tuple[int, np.ndarray]:
        """The privileged teacher's row for the current window and its safe rows (bool per
        row, sorted order; see the module docstring)."""
        if self.teacher_stage is None or self.teacher_params is None:
            raise RuntimeError("this env was made without a teacher")
        assert self._last is not None and self._window is not None and self.sim.task is not None
        state = self._last.state
        free = np.zeros_like(self._last.frame.cost_scaled)
        longer = self.teacher_stage.compute(
            state.planar, free, free.astype(bool), self.sim.perception.mapping(state),
            tuple(self.sim.task.goal),
        )  # fmt: skip
        # Same window and sample order as the stage's, only longer rollouts.
        poses = np.asarray(longer["trajectories"])[:, :, :2]  # (samples, steps, 2)
        t = np.arange(1, poses.shape[1] + 1) * self.rollout_dt
        clearance = np.full(poses.shape[0], np.inf)
        radius = self.config.obstacles.radius
        for o in self.sim.obstacles:
            ahead = o.position + np.outer(t, o.speed * o.direction)  # (steps, 2)
            gap = np.linalg.norm(poses - ahead[None], axis=2).min(axis=1) - radius
            clearance = np.minimum(clearance, gap)
        by_row = clearance[np.asarray(self._window["order"])]
        safe = (by_row > self.teacher_params.margin) & np.asarray(self._window["feasible"], bool)
        first = np.nonzero(safe)[0]
        return (int(first[0]) if first.size else int(np.argmax(by_row))), safe

    def _observation(self) -> np.ndarray:
        assert self._window is not None
        return np.asarray(self._window["observation"], dtype=np.float32)

    def _info(self, current: bool = True) -> dict[str, Any]:
        """`current`: the window belongs to the latest state (not so after the last step)."""
        assert self._last is not None and self._window is not None
        order = np.asarray(self._window["order"])
        classic = int(self._window["sample"])
        extra = {}
        if self.teacher_stage and current:
            extra["teacher"], extra["teacher_safe"] = self.teacher_choice()
        return extra | {
            "outcome": self._last.outcome.value,
            "cause": self._last.cause,
            "d_goal": self._last.d_goal,
            # The classic DWA choice as an action of this env (its row in the sorted order).
            "classic": int(np.nonzero(order == classic)[0][0]) if classic >= 0 else -1,
            # Per row (sorted order): no critic vetoes it; what models.dwa_rl.deployed_action
            # masks the policy's logits with.
            "feasible": np.asarray(self._window["feasible"], dtype=bool),
            "min_obstacle_range": float(self._ranges.min()),
        }
