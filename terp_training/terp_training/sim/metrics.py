"""Navigation metrics of paper Sec. V-B, each computed from a recorded `Trajectory`.

- **success**: the episode ended within the goal tolerance (1 m) with no failure first.
- **CEG**, cumulative elevation gradient [m]: the integral of the robot's elevation gradient
  along its path, ``sum_t |dz/ds| * ds = sum_t |z_{t+1} - z_t|`` over control steps, with z the
  height of base_footprint. It is the total climb plus descent, so flat ground gives ~0 and
  every detour over a hill adds its height twice.
- **normalised trajectory length** [-]: path length ``sum_t ||p_{t+1} - p_t||`` (planar) over the
  straight-line start-goal distance, for successful and failed episodes alike.
- **goal heading deviation** [rad]: ``sum_t |alpha_goal_t|`` over control steps until the end
  (the paper's sum to t_goal), with alpha_goal the angle from the robot's heading to the goal
  direction, wrapped to (-pi, pi]. It depends on the control rate (10 Hz here), so the mean
  ``|alpha_goal|`` [deg] is reported beside it.
- also: max |roll| and |pitch| [deg], time to goal [s] (NaN unless successful), steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def wrap_angle(a):
    """Angle(s) [rad] wrapped to (-pi, pi]. A float gives a float (the same value as through
    numpy, bit for bit on any CPU: tested), anything else an array."""
    if isinstance(a, float):
        return -((-a + math.pi) % (2 * math.pi) - math.pi)
    return -((-np.asarray(a) + math.pi) % (2 * math.pi) - math.pi)


def goal_angle(x, y, yaw, goal: tuple[float, float]):
    """alpha_goal [rad]: from the heading `yaw` to the direction of `goal`, wrapped (floats in,
    a float out, through libm's atan2; arrays broadcast, through numpy's, which may differ from
    libm's in the last bits where numpy runs its own SIMD loop, e.g. with AVX-512: tested)."""
    if isinstance(x, float) and isinstance(y, float) and isinstance(yaw, float):
        return wrap_angle(math.atan2(goal[1] - y, goal[0] - x) - yaw)
    return wrap_angle(np.arctan2(goal[1] - np.asarray(y), goal[0] - np.asarray(x)) - yaw)


STATE_FIELDS = ("t", "x", "y", "z", "roll", "pitch", "yaw", "v", "omega")


@dataclass
class Trajectory:
    """Robot states at every control step of one episode (append with `record`)."""

    goal: tuple[float, float]
    t: list[float] = field(default_factory=list)
    x: list[float] = field(default_factory=list)
    y: list[float] = field(default_factory=list)
    z: list[float] = field(default_factory=list)
    roll: list[float] = field(default_factory=list)
    pitch: list[float] = field(default_factory=list)
    yaw: list[float] = field(default_factory=list)
    v: list[float] = field(default_factory=list)
    omega: list[float] = field(default_factory=list)

    def record(self, state) -> None:
        """Appends a HuskyState (anything with t, x, y, z, roll, pitch, yaw, v, omega)."""
        for name in STATE_FIELDS:
            getattr(self, name).append(float(getattr(state, name)))

    def __len__(self) -> int:
        return len(self.t)

    def arrays(self) -> dict[str, np.ndarray]:
        out = {name: np.asarray(getattr(self, name)) for name in STATE_FIELDS}
        out["alpha_goal"] = goal_angle(out["x"], out["y"], out["yaw"], self.goal)
        return out


def cumulative_elevation_gradient(z) -> float:
    """CEG [m] = sum |z_{t+1} - z_t| (see the module docstring)."""
    return float(np.abs(np.diff(np.asarray(z, dtype=float))).sum())


def path_length(x, y) -> float:
    """Planar path length [m]."""
    return float(np.hypot(np.diff(np.asarray(x, float)), np.diff(np.asarray(y, float))).sum())


def goal_heading_deviation(alpha_goal) -> float:
    """sum |alpha_goal| [rad] over control steps."""
    return float(np.abs(np.asarray(alpha_goal, dtype=float)).sum())


def episode_metrics(
    trajectory: Trajectory, start: tuple[float, float], outcome: str, cause: str = ""
) -> dict[str, float | str | bool | int]:
    """Every metric of one episode as a JSON-friendly dict."""
    if len(trajectory) == 0:
        raise ValueError("an empty trajectory has no metrics")
    a = trajectory.arrays()
    straight = math.dist(start, trajectory.goal)
    if straight <= 0:
        raise ValueError("start and goal coincide: the normalised length is undefined")
    success = outcome == "success"
    return {
        "outcome": outcome,
        "cause": cause,
        "success": success,
        "ceg_m": cumulative_elevation_gradient(a["z"]),
        "path_length_m": path_length(a["x"], a["y"]),
        "straight_line_m": straight,
        "normalized_length": path_length(a["x"], a["y"]) / straight,
        "heading_deviation_rad": goal_heading_deviation(a["alpha_goal"]),
        "mean_abs_alpha_goal_deg": float(np.degrees(np.abs(a["alpha_goal"]).mean())),
        "max_abs_roll_deg": float(np.degrees(np.abs(a["roll"]).max())),
        "max_abs_pitch_deg": float(np.degrees(np.abs(a["pitch"]).max())),
        "time_to_goal_s": float(a["t"][-1] - a["t"][0]) if success else float("nan"),
        "duration_s": float(a["t"][-1] - a["t"][0]),
        "steps": len(trajectory),
    }
