"""What both envs share: a NavigationSim built from keyword overrides, reset, episode ends."""

from __future__ import annotations

from dataclasses import fields
from typing import Any, ClassVar

import gymnasium as gym

from terp_training.sim.navigation import NavigationSim, SimConfig, StepResult, families_arg
from terp_training.sim.task import Outcome


class SimEnv(gym.Env):
    """Base of the TERP envs: owns the NavigationSim and its episode resets.

    `families` and `sim` (SimConfig overrides, see `make_config`) adjust `default_config`.
    ``reset(options=...)`` takes "family", "terrain" (a Terrain) and "task" (a Task).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(
        self,
        default_config: SimConfig,
        families: str | tuple[str, ...] | None,
        sim: dict[str, Any] | None,
        config: SimConfig | None,
    ) -> None:
        overrides = dict(sim or {})
        if families is not None:
            overrides["families"] = families
        self.config = make_config(config or default_config, overrides)
        self.sim = NavigationSim(self.config)
        self._last: StepResult | None = None

    def _reset_sim(self, seed: int | None, options: dict[str, Any] | None) -> StepResult:
        super().reset(seed=seed)
        options = options or {}
        self._last = self.sim.reset(
            self.np_random,
            family=options.get("family"),
            terrain=options.get("terrain"),
            task=options.get("task"),
        )
        return self._last

    def close(self) -> None:
        self.sim.close()


def make_config(base: SimConfig, overrides: dict[str, Any] | None) -> SimConfig:
    """`base` with overrides: top-level SimConfig fields, or "part.key" for a nested Params
    field (e.g. {"task.time_limit": 60, "perception": "lidar"}). Unknown keys are errors."""
    overrides = dict(overrides or {})
    top = {f.name for f in fields(SimConfig)}
    nested: dict[str, dict[str, Any]] = {}
    plain: dict[str, Any] = {}
    for key, value in overrides.items():
        part, _, name = key.partition(".")
        if part not in top:
            raise KeyError(f"unknown sim setting {key!r}; top-level keys: {sorted(top)}")
        if name:
            nested.setdefault(part, {})[name] = value
        else:
            plain[part] = value
    if "families" in plain:
        plain["families"] = families_arg(plain["families"])
    values = {f.name: getattr(base, f.name) for f in fields(SimConfig)} | plain
    for part, changes in nested.items():
        current = values[part]
        values[part] = (
            {**current, **changes}
            if isinstance(current, dict)
            else current.replace(**_check_keys(current, part, changes))
        )
    return SimConfig(**values)


def _check_keys(params: Any, part: str, changes: dict[str, Any]) -> dict[str, Any]:
    known = {f.name for f in fields(params)}
    unknown = sorted(set(changes) - known)
    if unknown:
        raise KeyError(f"unknown {part} settings {unknown}; known: {sorted(known)}")
    return changes


def termination(outcome: Outcome) -> tuple[bool, bool]:
    """(terminated, truncated): a timeout truncates (the state is not terminal), every other
    end of the episode terminates it."""
    if outcome is Outcome.RUNNING:
        return False, False
    if outcome is Outcome.TIMEOUT:
        return False, True
    return True, False
