"""The fast world: a kinematic Husky on a `Terrain`, the training simulator beside pybullet.

`KinematicWorld` has `HuskyWorld`'s interface (reset, command, step, state, collisions,
obstacles, cast_rays), so `NavigationSim(SimConfig(physics="kinematic"))` and both envs run on
it unchanged. The robot is the C++ core's `KinematicHusky` (kinematic_husky.h): it drives
exactly as commanded and stands on the terrain by the four wheel contacts and the chassis box
of `restOnGround`, the stance model the tilt critic and the benchmark's line statistics use (for
the simulator as a rigid body on wheels of the Husky's radius), and slides sideways where a
slope's roll exceeds its axle friction (`HuskyParams.slip_gain`). It has no dynamics: no
momentum, no bounce, no tipping past the plane of its wheels.
How far its episodes agree with pybullet's is measured (docs/simulation.md, "The fast
world"); pybullet stays the evaluation simulator.

What collides: the chassis when the terrain under its box rises above the clearance, and any
obstacle whose footprint disc reaches the chassis box or the box around the wheels (seen from
above: the cylinders stand taller than the Husky).
"""

from __future__ import annotations

import math

import numpy as np

from terp_training import core
from terp_training.sim.terrain import Terrain
from terp_training.sim.world import HuskyParams, HuskyState, RayScene, clipped_command


class KinematicWorld:
    """A kinematic Husky on a terrain, with kinematic obstacles (see the module docstring).

    Call order as HuskyWorld: ``reset(terrain, x, y, yaw)`` -> repeated ``command(v, omega)`` +
    ``step()`` -> ``state()`` / ``collisions()`` ... -> ``close()``.
    """

    def __init__(self, params: HuskyParams | None = None) -> None:
        self.params = params or HuskyParams()
        self.terrain: Terrain | None = None
        self._robot: core.KinematicHusky | None = None
        self._scene: RayScene | None = None
        self._discs: dict[int, tuple[float, float, float]] = {}  # body -> (x, y, radius)
        self._discs_changed = False
        self._command = (0.0, 0.0)

    # ---- building the scene ----------------------------------------------------------------
    def reset(self, terrain: Terrain, x: float, y: float, yaw: float) -> HuskyState:
        """Stands the Husky at (x, y) [m] facing `yaw` [rad] on `terrain`, at rest."""
        if not math.isfinite(float(terrain.height_at(x, y))):
            raise ValueError(f"start ({x:.2f}, {y:.2f}) m lies outside the terrain")
        p = self.params
        if self.terrain is not terrain or self._robot is None:
            self._robot = core.KinematicHusky(
                terrain.heights,
                terrain.origin[0],
                terrain.origin[1],
                terrain.resolution,
                {
                    "max_v": p.max_v,
                    "max_omega": p.max_omega,
                    "control_dt": 1.0 / p.control_hz,
                    "wheel_radius": p.wheel_radius,
                    "track": p.track,
                    "lateral_friction": p.friction * p.lateral_friction_scale,
                    "slip_gain": p.slip_gain,
                },
            )
            self._scene = RayScene(terrain)
            self.terrain = terrain
        assert self._scene is not None
        self._scene.clear()
        self._robot.set_discs(np.zeros((0, 3)))
        self._discs = {}
        self._discs_changed = False
        self._robot.reset(x, y, yaw)
        self._command = (0.0, 0.0)
        return self.state()

    def add_obstacle(self, x: float, y: float, radius: float, height: float) -> int:
        """A kinematic cylinder standing on the ground at (x, y) [m]; returns its id."""
        assert self.terrain is not None and self._scene is not None, "reset() first"
        body = len(self._discs)
        ground = float(self.terrain.height_at(x, y))
        self._discs[body] = (x, y, radius)
        self._scene.set_cylinder(body, x, y, ground, ground + height, radius)
        self._discs_changed = True
        return body

    def obstacle_cylinders(self) -> list[tuple[float, float, float, float, float]]:
        """(x, y, bottom, top, radius) [m] of every obstacle, where it stands now."""
        return self._scene.cylinders() if self._scene is not None else []

    def move_obstacle(self, body: int, x: float, y: float) -> None:
        """Moves obstacle `body` to (x, y) [m], keeping its height above the ground."""
        assert self.terrain is not None and self._scene is not None
        _, _, bottom, top, radius = self._scene.cylinder(body)
        ground = float(self.terrain.height_at(x, y))
        self._discs[body] = (x, y, radius)
        self._scene.set_cylinder(body, x, y, ground, ground + top - bottom, radius)
        self._discs_changed = True

    def cast_rays(
        self, origin: np.ndarray, directions: np.ndarray, max_range: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """As HuskyWorld.cast_rays: the terrain and the obstacles' cylinders."""
        assert self._scene is not None, "reset() first"
        return self._scene.cast(origin, directions, max_range)

    # ---- driving -----------------------------------------------------------------------------
    def command(self, v: float, omega: float) -> tuple[float, float]:
        """Sets (v, omega) [m/s, rad/s] for the next step, clipped; returns what was applied."""
        self._command = clipped_command(self.params, v, omega)
        return self._command

    def step(self) -> HuskyState:
        """Advances one control period (1 / control_hz)."""
        assert self._robot is not None, "reset() first"
        self._sync_discs()
        self._robot.step(*self._command)
        return self.state()

    def _sync_discs(self) -> None:
        if self._discs_changed and self._robot is not None:
            self._robot.set_discs(np.array(list(self._discs.values())).reshape(-1, 3))
            self._discs_changed = False

    # ---- reading -----------------------------------------------------------------------------
    def state(self) -> HuskyState:
        assert self._robot is not None, "reset() first"
        s = self._robot.state
        return HuskyState(
            t=s.t, x=s.x, y=s.y, z=s.z, roll=s.roll, pitch=s.pitch, yaw=s.yaw, v=s.v,
            omega=s.omega, up_z=s.up_z,
        )  # fmt: skip

    def base_footprint(self) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] and rotation matrix (3 x 3) of base_footprint in the world (ZYX)."""
        s = self.state()
        cr, sr = math.cos(s.roll), math.sin(s.roll)
        cp, sp = math.cos(s.pitch), math.sin(s.pitch)
        cy, sy = math.cos(s.yaw), math.sin(s.yaw)
        rot = np.array(
            [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ]
        )
        return np.array([s.x, s.y, s.z]), rot

    def collisions(self) -> tuple[bool, set[int]]:
        """(the terrain touches the chassis, the obstacles touching the robot) now."""
        assert self._robot is not None, "reset() first"
        self._sync_discs()
        s = self._robot.state
        return bool(s.chassis_contact), set(s.touched)

    def close(self) -> None:
        self._robot = None

    def __enter__(self) -> KinematicWorld:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
