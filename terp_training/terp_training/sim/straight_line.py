"""What lies on the straight line from a task's start to its goal, from the terrain alone.

The benchmark protocol (docs/evaluation.md) splits its tasks by whether a robot that drives
straight to the goal could arrive: a task has a *hazard on the line* when the strip a Husky's
wheels sweep along that line (`LineParams.strip_width`, its 0.57 m track plus the tyres) is not
drivable by the stability limit. Three statistics decide it, none of them from any planner:

- ``max_slope_deg``: the steepest ground slope [deg] at a terrain sample inside the strip;
- ``max_step_m``: the largest height difference [m] between two neighbouring samples (one
  sample apart, 0.2 m by default) with at least one inside the strip: a kerb, a wall or a
  ditch's edge shows as a step above the chassis clearance;
- ``max_tilt_deg``: the largest roll or pitch [deg] of a Husky standing on the line with the
  line's heading, every `spacing` metres, from its four wheel contact heights;
- ``max_protrusion_m``: the most the ground under its chassis box rises above the plane of its
  wheels there: a wall, a rock, a kerb's edge or a ditch's rim under the body or its bumpers.

The line is drivable when ``max_tilt_deg <= max_tilt`` and ``max_protrusion_m <= clearance``:
the robot standing anywhere on it neither exceeds the stability limit nor touches the ground
with its chassis (the two failures the simulation's outcome detector reports). The step is
reported, not judged: on steep smooth hills a neighbouring sample differs by more than the
clearance without anything the chassis could touch.

A quasi-static prediction is not the drive: near the limits a moving robot on interpolated
ground ends up either side of them (30-32 deg lines were crossed at 26-30 deg in a validation
run). So the benchmark's subsets keep a margin both ways (`kind`): a line is a *hazard* beyond
the limits by more than `tilt_margin` / `protrusion_margin`, *clear* within them by as much,
and *marginal* in between (no benchmark task is marginal).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from terp_training.params import Params, param
from terp_training.sim.terrain import Terrain


@dataclass(frozen=True)
class LineParams(Params):
    strip_width: float = param(0.6, "m", 0.05, 5.0, "width of the strip the wheels sweep")
    max_tilt: float = param(30.0, "deg", 1.0, 89.0, "stability limit (TaskParams.max_tilt)")
    clearance: float = param(
        0.136, "m", 0.01, 2.0, "chassis bottom above the wheel plane (husky.urdf, docs/sources.md)"
    )
    chassis_length: float = param(1.0074, "m", 0.1, 5.0, "chassis box, bumper to bumper")
    chassis_width: float = param(0.5709, "m", 0.1, 5.0, "chassis box, side to side")
    wheelbase: float = param(0.512, "m", 0.1, 3.0, "front to rear wheel contacts (husky.urdf)")
    track: float = param(0.5708, "m", 0.1, 3.0, "left to right wheel contacts (husky.urdf)")
    spacing: float = param(0.1, "m", 0.01, 1.0, "spacing of the poses the tilt is taken at")
    tilt_margin: float = param(3.0, "deg", 0.0, 30.0, "hazard beyond, clear within the limit by")
    protrusion_margin: float = param(0.03, "m", 0.0, 1.0, "the same for the chassis clearance")


@dataclass(frozen=True)
class LineStats:
    max_slope_deg: float
    max_step_m: float
    max_tilt_deg: float
    max_protrusion_m: float
    drivable: bool  # within the limits (no margin)
    kind: str  # "hazard", "clear" or "marginal" (LineParams' margins; module docstring)

    @property
    def hazard(self) -> bool:
        """A hazard on the line: a robot driving straight meets ground beyond its limits (by
        more than the margin)."""
        return self.kind == "hazard"

    @property
    def clear(self) -> bool:
        """A clear line: within the limits by more than the margin all along."""
        return self.kind == "clear"

    def as_dict(self) -> dict[str, float | bool | str]:
        return {**asdict(self), "hazard": self.hazard}


def strip_mask(terrain: Terrain, start, goal, width: float) -> np.ndarray:
    """Samples within width / 2 of the segment start-goal [m] (a boolean array like heights)."""
    px, py = np.meshgrid(*terrain.sample_axes())
    a = np.asarray(start, dtype=float)
    d = np.asarray(goal, dtype=float) - a
    length2 = float(d @ d)
    t = 0.0 if length2 == 0 else np.clip(((px - a[0]) * d[0] + (py - a[1]) * d[1]) / length2, 0, 1)
    return np.hypot(px - (a[0] + t * d[0]), py - (a[1] + t * d[1])) <= width / 2


def line_stats(terrain: Terrain, start, goal, params: LineParams | None = None) -> LineStats:
    """The statistics of the straight line from `start` to `goal` (world [m]) on `terrain`."""
    p = params or LineParams()
    strip = strip_mask(terrain, start, goal, p.strip_width)
    if not strip.any():
        raise ValueError(f"the line {start} -> {goal} does not cross the terrain")
    slope = float(terrain.slope_deg()[strip].max())
    h = terrain.heights
    step = 0.0
    # Neighbour pairs along rows, columns and both diagonals; a pair counts when either
    # sample lies in the strip.
    for a, b, sa, sb in (
        (h[:, 1:], h[:, :-1], strip[:, 1:], strip[:, :-1]),
        (h[1:, :], h[:-1, :], strip[1:, :], strip[:-1, :]),
        (h[1:, 1:], h[:-1, :-1], strip[1:, 1:], strip[:-1, :-1]),
        (h[1:, :-1], h[:-1, 1:], strip[1:, :-1], strip[:-1, 1:]),
    ):
        near = sa | sb
        if near.any():
            step = max(step, float(np.abs(a - b)[near].max()))
    tilt, rise = footprint_along(terrain, start, goal, p)
    if tilt > p.max_tilt + p.tilt_margin or rise > p.clearance + p.protrusion_margin:
        kind = "hazard"
    elif tilt <= p.max_tilt - p.tilt_margin and rise <= p.clearance - p.protrusion_margin:
        kind = "clear"
    else:
        kind = "marginal"
    drivable = bool(tilt <= p.max_tilt and rise <= p.clearance)
    return LineStats(slope, step, tilt, rise, drivable, kind)


def footprint_along(
    terrain: Terrain, start, goal, params: LineParams | None = None
) -> tuple[float, float]:
    """(largest |roll| or |pitch| [deg], largest protrusion [m]) of a Husky standing on the line,
    heading along it, every `spacing` metres (both ends included). Its wheels stand on the
    heights under their four contacts; the tilt is that of the plane through them (the larger of
    its slope angles along and across the line), the protrusion the most the ground under the
    chassis box rises above that plane. The stances are the C++ core's (`restOnGround`, through
    `terrain.stances`): the tilt critic and the kinematic simulator stand the robot the same way."""
    p = params or LineParams()
    a = np.asarray(start, dtype=float)
    d = np.asarray(goal, dtype=float) - a
    length = float(np.hypot(*d))
    u = d / length if length > 0 else np.array([1.0, 0.0])
    s = np.linspace(0.0, length, max(2, math.ceil(length / p.spacing) + 1))
    centres = a + s[:, None] * u  # (poses, 2)
    poses = np.column_stack([centres, np.full(len(s), math.atan2(u[1], u[0]))])
    stance = terrain.stances(poses, body_geometry(p))
    along, across, protrusion = stance[:, 1], stance[:, 2], stance[:, 5]
    tilt = np.degrees(np.arctan(np.fmax(np.abs(along), np.abs(across))))
    # NaN (part of the robot off the terrain) is ignored where the rest is known.
    worst_tilt = float(np.nanmax(tilt)) if np.isfinite(tilt).any() else math.nan
    worst_rise = float(np.nanmax(protrusion)) if np.isfinite(protrusion).any() else math.nan
    return worst_tilt, max(worst_rise, 0.0)


def body_geometry(params: LineParams) -> dict[str, float | bool]:
    """The Husky's contacts and chassis box of `params`, as the core's KinematicHusky takes them:
    point contacts under the axles and the least-squares plane through them (wheel_radius 0, not
    rigid), as the tilt critic stands the robot."""
    return {
        "wheel_radius": 0.0,
        "rigid": False,
        "wheelbase": params.wheelbase,
        "track": params.track,
        "chassis_length": params.chassis_length,
        "chassis_width": params.chassis_width,
        "clearance": params.clearance,
    }
