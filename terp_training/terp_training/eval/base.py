"""The interface every benchmark method implements (`eval.methods`, `eval.anchors`)."""

from __future__ import annotations

import hashlib
from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any, ClassVar

from terp_training.sim.navigation import NavigationSim, StepResult


class Method(ABC):
    """One navigation method. `start` is called at every episode start, `act` every step."""

    key: ClassVar[str]
    label: ClassVar[str]
    anchor: ClassVar[bool] = False  # a sanity anchor (eval.anchors), not a method of Table I

    def costmap(self) -> dict[str, Any]:
        """Cost-map core settings this method's episodes run with (default: uniform mask)."""
        return {}

    def fixed_costmap(self) -> dict[str, Any]:
        """The settings that make the method what it is: an evaluation's own cost-map settings
        (`terp-eval --costmap`) do not override them (TERP without attention stays uniform when
        TERP is given another mask)."""
        return {}

    def costmap_under(self, settings: dict[str, Any]) -> dict[str, Any]:
        """The method's cost-map settings under an evaluation's `settings`."""
        return {**self.costmap(), **settings, **self.fixed_costmap()}

    def configuration(self) -> dict[str, Any]:
        """What besides the code decides this method's episodes: its parameters and its model
        files (by content). A results folder records it, so a resumed run cannot mix two."""
        return {}

    def start(self, sim: NavigationSim) -> None:  # noqa: B027 (optional hook)
        """A new episode has begun in `sim` (its task is set)."""

    @abstractmethod
    def act(self, sim: NavigationSim, step: StepResult) -> tuple[float, float]:
        """(v [m/s], omega [rad/s]) for the step after `step`."""

    def snapshot(self) -> dict[str, Any]:
        """What the method planned last (for figures): any of "waypoint", "path" (k x 2 world
        points), "candidates", "arcs"; empty when it plans nothing visible."""
        return {}


def file_fingerprint(path: str | Path) -> str:
    """ "<file name> sha256:<first 16 hex digits>": how a results folder records a model."""
    digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
    return f"{Path(path).name} sha256:{digest}"


def goal_of(sim: NavigationSim) -> tuple[float, float]:
    assert sim.task is not None, "start() needs a task"
    return sim.task.goal
