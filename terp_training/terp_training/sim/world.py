"""The physics world: a Clearpath Husky (pybullet_data's URDF) on a `Terrain`, in pybullet.

Each `HuskyWorld` owns one pybullet client (DIRECT, no window), so several worlds can live in
one process (vectorised envs). `reset()` rebuilds everything from scratch (terrain body, robot,
obstacles): pybullet then replays the same physics for the same commands, which is what makes
the environments deterministic.

Driving: a (v, omega) command [m/s, rad/s], clipped to `HuskyParams`' limits, becomes the
wheels' target angular velocities of a differential drive,
``w_left = (v - d) / r``, ``w_right = (v + d) / r``, held by the wheel motors with at most
`wheel_torque` each. A skid-steer Husky scrubs its wheels sideways to turn, so the plain
``d = omega * track / 2`` turns it far slower than asked and the shortfall depends on the ground
(measured here on flat ground at friction 1.0: 0.04 rad/s for 0.4 asked). So d is a feed-forward
over an effective track (`track_scale` x the geometric one; Clearpath's own controller uses 1.875)
plus a PI loop on the measured yaw rate, run at the physics rate: the robot then turns at the
commanded rate wherever its wheels can, which is what every planner here assumes.

Friction: Bullet's default friction cone couples the two friction directions of a contact, so
the budget mu N is shared between rolling and the axle direction. A Husky has no suspension; on
uneven ground it often stands on one diagonal wheel pair, whose contacts then carry large lateral
forces, and the cone leaves those wheels too little rolling friction to yaw the robot: it spins its
wheels in place whatever it is commanded (traced in a medium-elevation benchmark episode; 6 of 18
nearby poses could not turn in place). The worlds therefore use Bullet's box friction (each
direction limited to mu N on its own), under which the same poses all turn at the commanded rate.

Poses are of ``base_footprint`` (the point on the ground under the robot's centre), not of
pybullet's inertial frame.
"""

from __future__ import annotations

import contextlib
import math
import os
from dataclasses import dataclass

import numpy as np

from terp_training import core
from terp_training.params import Params, param
from terp_training.sim.terrain import Terrain

WHEEL_JOINTS = ("front_left_wheel", "rear_left_wheel", "front_right_wheel", "rear_right_wheel")


@dataclass(frozen=True)
class HuskyParams(Params):
    """The simulated Husky and its physics (limits from the Husky datasheet, docs/sources.md)."""

    max_v: float = param(1.0, "m/s", 0.0, 3.0, "speed limit, both ways (Husky datasheet: 1.0)")
    max_omega: float = param(2.0, "rad/s", 0.0, 6.0, "yaw-rate limit, both ways")
    wheel_radius: float = param(0.178, "m", 0.05, 0.5, "rolling radius (measured: v tracks)")
    track: float = param(0.5708, "m", 0.1, 2.0, "distance between left and right wheels")
    track_scale: float = param(1.5, "", 1.0, 5.0, "effective / geometric track (skid steer)")
    yaw_kp: float = param(0.3, "m/rad", 0.0, 50.0, "yaw-rate loop: proportional gain")
    yaw_ki: float = param(3.0, "m/rad/s", 0.0, 100.0, "yaw-rate loop: integral gain")
    yaw_authority: float = param(
        0.15, "m/s", 0.0, 2.0, "most the loop may add to the wheel speed difference"
    )
    wheel_torque: float = param(50.0, "N m", 1.0, 500.0, "torque limit per wheel motor")
    friction: float = param(1.0, "", 0.05, 3.0, "wheel-terrain friction coefficient")
    lateral_friction_scale: float = param(
        0.3, "", 0.05, 1.0, "wheel friction along the axle / along the rolling direction"
    )
    slip_gain: float = param(
        1.0,
        "m/s",
        0.0,
        10.0,
        "kinematic world: side slip per unit of |tan roll| beyond the "
        "axle friction (friction x lateral_friction_scale); fitted to pybullet, training block",
    )
    physics_hz: float = param(240.0, "Hz", 60.0, 2000.0, "physics step rate")
    control_hz: float = param(10.0, "Hz", 1.0, 100.0, "command rate")
    spawn_height: float = param(0.05, "m", 0.0, 1.0, "drop height above the ground at reset")
    settle_time: float = param(0.5, "s", 0.0, 5.0, "zero-command time after a reset")

    def __post_init__(self) -> None:
        super().__post_init__()
        ratio = self.physics_hz / self.control_hz
        if abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"HuskyParams.physics_hz ({self.physics_hz}) must be a multiple of control_hz "
                f"({self.control_hz})"
            )

    @property
    def substeps(self) -> int:
        return round(self.physics_hz / self.control_hz)


@dataclass(frozen=True)
class HuskyState:
    """The robot at one control step: base_footprint pose in the world, velocities."""

    t: float  # [s] since reset
    x: float  # [m]
    y: float
    z: float
    roll: float  # [rad]
    pitch: float
    yaw: float
    v: float  # [m/s] forward speed (body x)
    omega: float  # [rad/s] yaw rate (world z)
    up_z: float  # z component of the body's up axis (< 0: upside down)

    @property
    def pose(self) -> tuple[float, float, float, float]:
        """(x, y, z, yaw): the pose the cost-map core takes."""
        return (self.x, self.y, self.z, self.yaw)

    @property
    def planar(self) -> tuple[float, float, float, float, float]:
        """(x, y, yaw, v, omega): the state the planner core takes."""
        return (self.x, self.y, self.yaw, self.v, self.omega)


@contextlib.contextmanager
def _quiet_fds():
    """Silences C-level stdout/stderr (pybullet's URDF importer prints warnings there)."""
    saved = [os.dup(1), os.dup(2)]
    with open(os.devnull, "w") as null:
        try:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
            yield
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)


with _quiet_fds():  # pybullet prints its build time to stdout on import
    import pybullet
    import pybullet_data
    from pybullet_utils import bullet_client


def clipped_command(params: HuskyParams, v: float, omega: float) -> tuple[float, float]:
    """(v, omega) [m/s, rad/s] within the Husky's limits; ValueError if either is not finite.
    What both worlds apply."""
    if not (math.isfinite(v) and math.isfinite(omega)):
        raise ValueError(f"command must be finite, got v={v}, omega={omega}")
    return (
        min(max(float(v), -params.max_v), params.max_v),
        min(max(float(omega), -params.max_omega), params.max_omega),
    )


class RayScene:
    """What the LiDAR's rays see: the terrain as Bullet triangulates it and the obstacles'
    cylinders, cast by the core's HeightfieldScene (tests/test_lidar.py compares it with
    pybullet's ray test). Both worlds keep one."""

    def __init__(self, terrain: Terrain) -> None:
        self._scene = core.HeightfieldScene(
            terrain.heights, terrain.origin[0], terrain.origin[1], terrain.resolution
        )
        self._cylinders: dict[int, tuple[float, float, float, float, float]] = {}
        self._changed = True

    def set_cylinder(
        self, key: int, x: float, y: float, bottom: float, top: float, radius: float
    ) -> None:
        """Adds or moves cylinder `key` (axis at (x, y), from `bottom` to `top`) [m]."""
        self._cylinders[key] = (x, y, bottom, top, radius)
        self._changed = True

    def clear(self) -> None:
        """Removes every cylinder."""
        self._cylinders = {}
        self._changed = True

    def cylinder(self, key: int) -> tuple[float, float, float, float, float]:
        """(x, y, bottom, top, radius) [m] of cylinder `key`."""
        return self._cylinders[key]

    def cylinders(self) -> list[tuple[float, float, float, float, float]]:
        """(x, y, bottom, top, radius) [m] of every cylinder."""
        return list(self._cylinders.values())

    def cast(
        self, origin: np.ndarray, directions: np.ndarray, max_range: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(hit: bool (N,), ranges [m] (N,), max_range where nothing was hit) of rays from
        `origin` along unit `directions` (N, 3)."""
        if self._changed:
            self._scene.set_cylinders(np.array(list(self._cylinders.values())).reshape(-1, 5))
            self._changed = False
        ranges, hit = self._scene.cast(origin, directions, max_range)
        return hit >= 0, ranges


class HuskyWorld:
    """A Husky on a terrain, with optional kinematic obstacles; advanced one control step at a time.

    Call order: ``reset(terrain, x, y, yaw)`` -> repeated ``command(v, omega)`` + ``step()`` ->
    ``state()`` / ``contacts()`` ... -> ``close()``.
    """

    def __init__(self, params: HuskyParams | None = None) -> None:
        self.params = params or HuskyParams()
        with _quiet_fds():
            self._client = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
        self._client.setAdditionalSearchPath(pybullet_data.getDataPath())
        self.robot: int | None = None
        self.terrain_body: int | None = None
        self.terrain: Terrain | None = None
        self._scene: RayScene | None = None  # what cast_rays sees; cylinders keyed by body id
        self._wheels: list[int] = []
        self._inertial_offset = np.zeros(3)
        self._t = 0.0
        self._command = (0.0, 0.0)
        self._yaw_integral = 0.0

    @property
    def client(self) -> bullet_client.BulletClient:
        return self._client

    # ---- building the scene ----------------------------------------------------------------
    def reset(self, terrain: Terrain, x: float, y: float, yaw: float) -> HuskyState:
        """Rebuilds the world with the Husky standing at (x, y) [m] facing `yaw` [rad]."""
        p = self._client
        p.resetSimulation()
        p.setGravity(0, 0, -9.81)
        p.setTimeStep(1.0 / self.params.physics_hz)
        p.setPhysicsEngineParameter(enableConeFriction=0)  # box friction: see the module docstring
        self.terrain = terrain
        self.terrain_body = self._build_terrain(terrain)
        self._scene = RayScene(terrain)
        if not math.isfinite(float(terrain.height_at(x, y))):
            raise ValueError(f"start ({x:.2f}, {y:.2f}) m lies outside the terrain")
        # Drop from above the highest ground under the footprint so no wheel starts buried.
        dx, dy = np.meshgrid([-0.5, 0.0, 0.5], [-0.4, 0.0, 0.4])
        ground = np.nanmax(terrain.height_at(x + dx, y + dy))
        with _quiet_fds():
            self.robot = p.loadURDF(
                "husky/husky.urdf",
                [x, y, float(ground) + self.params.spawn_height],
                p.getQuaternionFromEuler([0, 0, yaw]),
                flags=pybullet.URDF_USE_INERTIA_FROM_FILE | pybullet.URDF_MERGE_FIXED_LINKS,
            )
        names = {
            p.getJointInfo(self.robot, j)[1].decode(): j for j in range(p.getNumJoints(self.robot))
        }
        missing = [n for n in WHEEL_JOINTS if n not in names]
        if missing:
            raise RuntimeError(f"husky.urdf has no joints {missing}")
        self._wheels = [names[n] for n in WHEEL_JOINTS]
        self._inertial_offset = np.asarray(p.getDynamicsInfo(self.robot, -1)[3])
        for j in self._wheels:  # the axle is the wheel link's y axis
            p.changeDynamics(
                self.robot,
                j,
                lateralFriction=self.params.friction,
                anisotropicFriction=[1.0, self.params.lateral_friction_scale, 1.0],
            )
        p.changeDynamics(self.terrain_body, -1, lateralFriction=self.params.friction)
        self._t = 0.0
        self._yaw_integral = 0.0
        self.command(0.0, 0.0)
        for _ in range(round(self.params.settle_time * self.params.physics_hz)):
            p.stepSimulation()
        self._t = 0.0
        return self.state()

    def _build_terrain(self, terrain: Terrain) -> int:
        """A static heightfield body whose surface matches `terrain.height_at` exactly."""
        p = self._client
        rows, cols = terrain.shape
        h = terrain.heights
        # Bullet's heightfield: width = x samples (our columns), data index = row * cols + col,
        # centred horizontally on the body origin and vertically on (min + max) / 2.
        shape = p.createCollisionShape(
            pybullet.GEOM_HEIGHTFIELD,
            meshScale=[terrain.resolution, terrain.resolution, 1.0],
            heightfieldData=h.ravel().tolist(),
            numHeightfieldRows=cols,
            numHeightfieldColumns=rows,
        )
        cx, cy = terrain.centre
        return p.createMultiBody(0, shape, -1, [cx, cy, (h.max() + h.min()) / 2])

    def add_obstacle(self, x: float, y: float, radius: float, height: float) -> int:
        """A kinematic cylinder standing on the ground at (x, y) [m]; returns its body id."""
        p = self._client
        assert self.terrain is not None, "reset() first"
        shape = p.createCollisionShape(pybullet.GEOM_CYLINDER, radius=radius, height=height)
        z = float(self.terrain.height_at(x, y)) + height / 2
        body = p.createMultiBody(0, shape, -1, [x, y, z])
        assert self._scene is not None
        self._scene.set_cylinder(body, x, y, z - height / 2, z + height / 2, radius)
        return body

    def obstacle_cylinders(self) -> list[tuple[float, float, float, float, float]]:
        """(x, y, bottom, top, radius) [m] of every obstacle, where it stands now."""
        return self._scene.cylinders() if self._scene is not None else []

    def move_obstacle(self, body: int, x: float, y: float) -> None:
        """Teleports a kinematic obstacle to (x, y) [m], keeping its height above the ground."""
        p = self._client
        assert self.terrain is not None
        pos, orn = p.getBasePositionAndOrientation(body)
        ground_then = pos[2]  # keep the same height offset from the ground
        old_ground = float(self.terrain.height_at(pos[0], pos[1]))
        new_ground = float(self.terrain.height_at(x, y))
        z = ground_then - old_ground + new_ground
        p.resetBasePositionAndOrientation(body, [x, y, z], orn)
        assert self._scene is not None
        _, _, bottom, top, radius = self._scene.cylinder(body)
        half = (top - bottom) / 2
        self._scene.set_cylinder(body, x, y, z - half, z + half, radius)

    def cast_rays(
        self, origin: np.ndarray, directions: np.ndarray, max_range: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Rays from `origin` along unit `directions` (N, 3) against the terrain and the
        obstacles: (hit: bool (N,), ranges [m] (N,), max_range where nothing was hit).

        The same geometry as pybullet's ray test (the heightfield as Bullet triangulates it,
        the obstacles' cylinders; tests/test_lidar.py compares the two), cast by the core's
        HeightfieldScene at a fraction of the cost. The robot is not in this scene: no ring of
        the VLP-16 on its mount reaches the body (docs/simulation.md)."""
        assert self._scene is not None, "reset() first"
        return self._scene.cast(origin, directions, max_range)

    # ---- driving -----------------------------------------------------------------------------
    def command(self, v: float, omega: float) -> tuple[float, float]:
        """Sets the wheel targets for (v, omega) [m/s, rad/s], clipped; returns what was applied."""
        self._command = clipped_command(self.params, v, omega)
        self._set_wheels(self._feed_forward(omega))
        return self._command

    def _feed_forward(self, omega: float) -> float:
        """Half wheel speed difference [m/s] for `omega` over the effective track."""
        return omega * self.params.track * self.params.track_scale / 2

    def _set_wheels(self, d: float) -> None:
        """Wheel targets for the command's v and a half speed difference d [m/s]."""
        pr = self.params
        v = self._command[0]
        left, right = (v - d) / pr.wheel_radius, (v + d) / pr.wheel_radius
        self._client.setJointMotorControlArray(
            self.robot,
            self._wheels,
            pybullet.VELOCITY_CONTROL,
            targetVelocities=[left, left, right, right],
            forces=[pr.wheel_torque] * 4,
        )

    def step(self) -> HuskyState:
        """Advances one control period (physics_hz / control_hz physics steps), closing the
        yaw-rate loop at every physics step."""
        pr = self.params
        dt = 1.0 / pr.physics_hz
        omega_ref = self._command[1]
        feed_forward = self._feed_forward(omega_ref)
        authority = pr.yaw_authority
        i_limit = authority / pr.yaw_ki if pr.yaw_ki > 0 else 0.0
        for _ in range(pr.substeps):
            error = omega_ref - self._client.getBaseVelocity(self.robot)[1][2]
            self._yaw_integral = float(np.clip(self._yaw_integral + error * dt, -i_limit, i_limit))
            correction = pr.yaw_kp * error + pr.yaw_ki * self._yaw_integral
            self._set_wheels(feed_forward + float(np.clip(correction, -authority, authority)))
            self._client.stepSimulation()
        self._t += 1.0 / pr.control_hz
        return self.state()

    # ---- reading -----------------------------------------------------------------------------
    def base_footprint(self) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] and rotation matrix (3 x 3) of base_footprint in the world."""
        pos, _, rot = self._base_pose()
        return pos, rot

    def _base_pose(self) -> tuple[np.ndarray, tuple[float, ...], np.ndarray]:
        """base_footprint position [m], the body quaternion and its rotation matrix."""
        pos, orn = self._client.getBasePositionAndOrientation(self.robot)
        rot = np.asarray(self._client.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return np.asarray(pos) - rot @ self._inertial_offset, orn, rot

    def state(self) -> HuskyState:
        p = self._client
        pos, orn, rot = self._base_pose()
        roll, pitch, yaw = p.getEulerFromQuaternion(orn)
        lin, ang = p.getBaseVelocity(self.robot)
        return HuskyState(
            t=self._t,
            x=float(pos[0]),
            y=float(pos[1]),
            z=float(pos[2]),
            roll=float(roll),
            pitch=float(pitch),
            yaw=float(yaw),
            v=float(np.dot(lin, rot[:, 0])),
            omega=float(ang[2]),
            up_z=float(rot[2, 2]),
        )

    def collisions(self) -> tuple[bool, set[int]]:
        """(whether the terrain touches the chassis, the obstacle bodies touching any part of
        the robot): what the outcome rules count as a collision (a wheel on the ground is
        none)."""
        contacts = self.contacts()
        return (self.terrain_body, -1) in contacts, {body for body, _ in contacts}

    def contacts(self) -> set[tuple[int, int]]:
        """(other body, robot link) of every contact now; link -1 is the chassis (the merged
        base, bumpers included), the others are the wheels."""
        return {(c[2], c[3]) for c in self._client.getContactPoints(bodyA=self.robot)}

    def close(self) -> None:
        with contextlib.suppress(pybullet.error):
            self._client.disconnect()

    def __enter__(self) -> HuskyWorld:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
