"""A simulated Velodyne VLP-16 on the Husky, by ray casting against the simulated world.

16 rings evenly spread over [-15, +15] deg of elevation, `azimuth_samples` beams per ring over
360 deg, mounted `mount_z` above base_footprint and tilting with the robot. Each hit's range
gets Gaussian noise of std `range_noise`; beams that hit nothing within `max_range` or hit
closer than `min_range` are dropped. Rays are cast by the world's ray scene (the C++ core's
HeightfieldScene: the terrain as Bullet triangulates it, and the obstacles), ~13x faster than
pybullet's own ray test, which `_cast_pybullet` keeps for the tests to compare with (it casts at
most `MAX_RAYS_PER_CALL` rays per call: 16 384 silently returns 16 383, docs/sources.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from terp_training.params import Params, param
from terp_training.sim.world import HuskyWorld

MAX_RAYS_PER_CALL = 16383


@dataclass(frozen=True)
class LidarParams(Params):
    rings: int = param(16, "", 1, 128, "laser rings (VLP-16: 16)")
    min_elevation: float = param(-15.0, "deg", -90.0, 90.0, "lowest ring")
    max_elevation: float = param(15.0, "deg", -90.0, 90.0, "highest ring")
    azimuth_samples: int = param(360, "", 8, 4000, "beams per ring over 360 deg (VLP-16: ~1800)")
    min_range: float = param(0.5, "m", 0.0, 10.0, "closer returns are dropped")
    # 20 m covers the 20 m x 20 m map (half-diagonal 14 m); ray cost grows with length.
    max_range: float = param(20.0, "m", 1.0, 200.0, "farther returns are dropped (VLP-16: 100)")
    range_noise: float = param(0.015, "m", 0.0, 1.0, "std of the range error (VLP-16: +-3 cm)")
    mount_x: float = param(0.0, "m", -1.0, 1.0, "sensor ahead of base_footprint")
    mount_z: float = param(0.6, "m", 0.1, 3.0, "sensor above base_footprint")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.max_elevation < self.min_elevation:
            raise ValueError("LidarParams.max_elevation must be >= min_elevation")
        if self.max_range <= self.min_range:
            raise ValueError("LidarParams.max_range must be > min_range")

    @property
    def num_rays(self) -> int:
        return self.rings * self.azimuth_samples


class Vlp16:
    """Ray-cast scans of a HuskyWorld. ``scan(rng)`` -> (N, 3) hit points in the world frame."""

    def __init__(self, world: HuskyWorld, params: LidarParams | None = None) -> None:
        self.world = world
        self.params = params or LidarParams()
        p = self.params
        elevation = np.radians(np.linspace(p.min_elevation, p.max_elevation, p.rings))
        azimuth = np.arange(p.azimuth_samples) * (2 * math.pi / p.azimuth_samples)
        e, a = np.meshgrid(elevation, azimuth, indexing="ij")
        # Unit beam directions in the sensor (= body) frame, ring-major.
        self._directions = np.stack(
            [np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)], axis=-1
        ).reshape(-1, 3)

        self._mount = np.array([p.mount_x, 0.0, p.mount_z])  # [m] in base_footprint

    def sensor_origin(self) -> tuple[np.ndarray, np.ndarray]:
        """Sensor position [m] in the world and the body rotation."""
        pos, rot = self.world.base_footprint()
        return pos + rot @ self._mount, rot

    def _cast(self, origin: np.ndarray, dirs: np.ndarray, max_range: float):
        """Casts rays from `origin` along unit `dirs` (N, 3) through the world's ray scene.

        Returns (hit: bool (N,), the ray hit the terrain or an obstacle within max_range;
        ranges [m] (N,), max_range where nothing was hit)."""
        return self.world.cast_rays(origin, dirs, max_range)

    def _cast_pybullet(self, origin: np.ndarray, dirs: np.ndarray, max_range: float):
        """The same through pybullet's ray test (the reference the tests compare with), at most
        MAX_RAYS_PER_CALL per call; hits on the robot itself count as no hit."""
        # pybullet reads (N, 3) float64 arrays as they are: no per-ray Python lists.
        starts = np.ascontiguousarray(np.broadcast_to(origin, dirs.shape), dtype=np.float64)
        ends = np.ascontiguousarray(origin + dirs * max_range, dtype=np.float64)
        fractions = np.empty(len(dirs))
        hit_ids = np.empty(len(dirs), dtype=np.int64)
        for lo in range(0, len(dirs), MAX_RAYS_PER_CALL):
            hi = min(lo + MAX_RAYS_PER_CALL, len(dirs))
            results = self.world.client.rayTestBatch(starts[lo:hi], ends[lo:hi], numThreads=0)
            hit_ids[lo:hi], fractions[lo:hi] = np.array([r[:3:2] for r in results]).T
        hit = (hit_ids >= 0) & (hit_ids != self.world.robot) & (fractions < 1.0)
        return hit, np.where(hit, fractions * max_range, max_range)

    def scan(self, rng: np.random.Generator | None = None, frame: str = "world") -> np.ndarray:
        """One full scan: (N, 3) float64 points [m] in the "world" (odom) frame, the "robot"
        frame (base_footprint, body axes) or the "sensor" frame (the robot's axes at the sensor).

        `rng` draws the range noise; pass the env's np_random for reproducible scans (without
        one, an unseeded generator is used).
        """
        if frame not in ("world", "robot", "sensor"):
            raise ValueError(f"frame must be 'world', 'robot' or 'sensor', got {frame!r}")
        p = self.params
        origin, rot = self.sensor_origin()
        dirs = self._directions @ rot.T
        hit, ranges = self._cast(origin, dirs, p.max_range)
        keep = hit & (ranges >= p.min_range)
        ranges = ranges[keep]
        if p.range_noise > 0:
            rng = rng if rng is not None else np.random.default_rng()
            ranges = ranges + rng.normal(0.0, p.range_noise, size=ranges.shape)
        if frame != "world":
            local = self._directions[keep] * ranges[:, None]
            return local + self._mount if frame == "robot" else local
        return origin + dirs[keep] * ranges[:, None]

    def planar_scan(
        self, beams: int = 180, height: float = 0.5, max_range: float = 8.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """A horizontal 2-D laser ring `height` [m] above base_footprint (obstacle sensing).

        Returns (ranges [m] of every beam, max_range where nothing was hit; (M, 2) world x, y of
        the hits, robot excluded).
        """
        pos, rot = self.world.base_footprint()
        origin = pos + rot @ np.array([0.0, 0.0, height])
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        angles = yaw + np.arange(beams) * (2 * math.pi / beams)
        dirs = np.stack([np.cos(angles), np.sin(angles), np.zeros(beams)], axis=-1)
        hit, ranges = self._cast(origin, dirs, max_range)
        points = origin[:2] + dirs[hit, :2] * ranges[hit, None]
        return ranges, points
