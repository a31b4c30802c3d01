"""The benchmark's scenarios: the paper's four terrains (Table I), and beyond the paper one with
moving obstacles (issue 37): medium terrain with two cylinders walking back and forth across the
start-goal line (`sim.navigation.ObstacleParams`' defaults: 0.3 m radius, 1 m high,
0.2-0.5 m/s, +-4 m about a point 30-85 % along the line).

A scenario's seeds come from its place in SCENARIOS (protocol: family k's episode i is seed
base + offset + 1000 k + i), so adding one keeps the others' episodes.
"""

from __future__ import annotations

PAPER_SCENARIOS = ("low", "medium", "high", "curb")  # Table I's, each its own terrain family
# Scenario -> (terrain family, cylinders crossing the line).
MOVING_SCENARIOS = {"crossing": ("medium", 2)}
SCENARIOS = PAPER_SCENARIOS + tuple(MOVING_SCENARIOS)


def _known(scenario: str) -> None:
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; known: {', '.join(SCENARIOS)}")


def scenario_family(scenario: str) -> str:
    """The terrain family of `scenario`'s episodes."""
    _known(scenario)
    return MOVING_SCENARIOS[scenario][0] if scenario in MOVING_SCENARIOS else scenario


def scenario_obstacles(scenario: str) -> int:
    """How many cylinders walk across the line in `scenario`'s episodes."""
    _known(scenario)
    return MOVING_SCENARIOS[scenario][1] if scenario in MOVING_SCENARIOS else 0
