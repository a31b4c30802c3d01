"""``TerpAttnDRL-v0``: the end-to-end Attn-DRL env of paper Sec. IV-B, with its reward.

Observation (a Dict):
  ``elevation``: E_N, (1, n, n) float32 [m], paper Eq. 3, from the C++ cost-map core;
  ``vector``: (25,) float32 = (d_goal [m], alpha_goal [rad], alpha_relative [rad],
  |roll| [rad], |pitch| [rad], h (n/2 = 20 values of G straight ahead [m/m], nearest first)).
Action: (a0, a1) in [-1, 1]^2 -> v = (a0 + 1) / 2 * max_v, omega = a1 * max_omega
(authors: 0.65 m/s, 0.4 rad/s).
Reward (paper Eq. 8-10 with the authors' weights, docs/sources.md), per control step:
  R = [w_dist * (d_goal_prev - d_goal) + w_stable * (cos^2 roll + cos^2 pitch)
       - w_head * |alpha_goal [deg]| - w_grad * sum_i w_i h_i] / divisor,
  w_i = 1.00, 0.95, ..., 0.05 (nearest first); + arrival_bonus on success, - failure_penalty
  on any failure (unstable, flipped, collision, stuck, off the map). A timeout truncates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from terp_training.envs.common import SimEnv, termination
from terp_training.params import Params, param
from terp_training.sim.navigation import SimConfig, StepResult
from terp_training.sim.task import Outcome, TaskParams


@dataclass(frozen=True)
class AttnDrlRewardParams(Params):
    w_dist: float = param(6000.0, "1/m", 0.0, 1e6, "per metre of progress to the goal")
    w_stable: float = param(45.0, "", 0.0, 1e6, "R_stable = cos^2 roll + cos^2 pitch")
    w_head: float = param(0.4, "1/deg", 0.0, 1e6, "per degree of alpha_goal magnitude")
    w_grad: float = param(2.2, "", 0.0, 1e6, "R_grad = w . h")
    divisor: float = param(5.0, "", 1e-6, 1e6, "the sum is divided by this")
    arrival_bonus: float = param(500.0, "", 0.0, 1e6, "added on reaching the goal")
    failure_penalty: float = param(500.0, "", 0.0, 1e6, "subtracted on a failure")
    max_v: float = param(0.65, "m/s", 0.0, 3.0, "v at a0 = 1 (a0 = -1: 0)")
    max_omega: float = param(0.4, "rad/s", 0.0, 6.0, "omega at a1 = +-1")

    def action_to_command(self, action) -> tuple[float, float]:
        """(a0, a1) in [-1, 1]^2 (clipped) -> (v [m/s], omega [rad/s]) (authors' scaling)."""
        a0, a1 = np.asarray(action, dtype=np.float64).reshape(2).tolist()
        a0, a1 = min(max(a0, -1.0), 1.0), min(max(a1, -1.0), 1.0)  # NaN stays NaN
        if not (math.isfinite(a0) and math.isfinite(a1)):
            raise ValueError(f"action must be finite, got {action}")
        return (a0 + 1.0) / 2.0 * self.max_v, a1 * self.max_omega

    def command_to_action(self, v, omega) -> np.ndarray:
        """(v [m/s], omega [rad/s]) -> (a0, a1), float32 (the inverse of
        TerpAttnDrlEnv.action_to_command); array arguments give (..., 2)."""
        a0 = 2.0 * np.asarray(v, dtype=np.float64) / self.max_v - 1.0
        a1 = np.asarray(omega, dtype=np.float64) / self.max_omega
        return np.stack([a0, a1], axis=-1).astype(np.float32)


def observation(step: StepResult) -> dict[str, np.ndarray]:
    """The Attn-DRL observation of a sim step (module docstring): what the actor sees in
    training, and in evaluation when it drives on its own."""
    frame, s = step.frame, step.state
    vector = np.concatenate(
        [
            [step.d_goal, step.alpha_goal, step.alpha_relative, abs(s.roll), abs(s.pitch)],
            np.asarray(frame.heading_gradient, dtype=np.float64),
        ]
    )
    return {
        "elevation": np.asarray(frame.normalized_elevation, dtype=np.float32)[None],
        "vector": vector.astype(np.float32),
    }


# Training episodes are shorter than evaluation ones (authors: at most 200-250 steps). The
# observation reads the current frame alone, never the cost-map's memory of the ground seen
# (which only the planner reads): no memory is kept (a third of a fast-world step's cost).
DEFAULT_CONFIG = SimConfig(task=TaskParams(time_limit=60.0), costmap={"memory_extent": 0.0})


class TerpAttnDrlEnv(SimEnv):
    """See the module docstring. Keyword `sim` overrides SimConfig settings (see
    `envs.common.make_config`), e.g. ``sim={"perception": "lidar"}``."""

    def __init__(
        self,
        families: str | tuple[str, ...] | None = None,
        sim: dict[str, Any] | None = None,
        reward: dict[str, Any] | None = None,
        config: SimConfig | None = None,
    ) -> None:
        self.reward_params = AttnDrlRewardParams.from_dict(reward)
        super().__init__(DEFAULT_CONFIG, families, sim, config)
        assert self.sim.perception is not None
        n = self.sim.perception.n
        self.heading_weights = np.linspace(1.0, 0.05, n // 2)
        # Finite bounds that no real value reaches: E is clamped to +-5 m by the core's
        # min/max_relative_z, angles lie in [-pi, pi], gradients of a 0.5 m grid stay < 100.
        half = n // 2
        vector_low = np.array([0.0, -np.pi, -np.pi, 0.0, 0.0] + [0.0] * half, np.float32)
        vector_high = np.array([1e4, np.pi, np.pi, np.pi, np.pi] + [1e3] * half, np.float32)
        self.observation_space = gym.spaces.Dict(
            {
                "elevation": gym.spaces.Box(-100.0, 100.0, (1, n, n), np.float32),
                "vector": gym.spaces.Box(vector_low, vector_high, dtype=np.float32),
            }
        )
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    # ---- Gymnasium API -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        first = self._reset_sim(seed, options)
        return self._observation(first), self._info(first)

    def step(self, action):
        if self._last is None:
            raise RuntimeError("reset() before step()")
        v, omega = self.action_to_command(action)
        previous = self._last
        self._last = self.sim.step(v, omega)
        reward = self.reward(previous, self._last)
        terminated, truncated = termination(self._last.outcome)
        info = self._info(self._last)
        if terminated or truncated:
            info["metrics"] = self.sim.metrics()
        return self._observation(self._last), reward, terminated, truncated, info

    # ---- pieces --------------------------------------------------------------------------------
    def action_to_command(self, action) -> tuple[float, float]:
        """(a0, a1) in [-1, 1]^2 -> (v [m/s], omega [rad/s]) (authors' scaling)."""
        return self.reward_params.action_to_command(action)

    def reward(self, previous: StepResult, current: StepResult) -> float:
        """Paper Eq. 8-10 for the step previous -> current (module docstring)."""
        p = self.reward_params
        roll, pitch = current.state.roll, current.state.pitch
        h = np.asarray(current.frame.heading_gradient, dtype=np.float64)
        r = (
            p.w_dist * (previous.d_goal - current.d_goal)
            + p.w_stable * (np.cos(roll) ** 2 + np.cos(pitch) ** 2)
            - p.w_head * abs(np.degrees(current.alpha_goal))
            - p.w_grad * float(self.heading_weights @ h[: len(self.heading_weights)])
        ) / p.divisor
        if current.outcome is Outcome.SUCCESS:
            r += p.arrival_bonus
        elif current.outcome.robot_failed:
            r -= p.failure_penalty
        return float(r)

    def _observation(self, step: StepResult) -> dict[str, np.ndarray]:
        return observation(step)

    @staticmethod
    def _info(step: StepResult) -> dict[str, Any]:
        return {"outcome": step.outcome.value, "cause": step.cause, "d_goal": step.d_goal}
