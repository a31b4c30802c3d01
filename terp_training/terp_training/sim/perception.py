"""What the agent sees: a TerrainFrame (E, E_N, G, h, A, C) from the C++ cost-map core.

Two sources feed the same core (``terp_training.core.TerrainCostmap``):

- ``"lidar"``: each `update()` casts a VLP-16 scan and inserts it (voxel filter, OctoMap), then
  extracts the robot-centred frame, exactly as the costmap_2d layer does on the robot: the scan
  goes in as a PointCloud2 would, float32 in the sensor's frame, placed by the sensor's pose.
  Every map in evaluation comes this way.
- ``"ground_truth"``: the robot-centred grid is read off the terrain (the highest of
  `subsamples` x `subsamples` bilinear samples in each cell, like the max-z the OctoMap keeps),
  and handed to the core from E onwards. Fast, for training; cells off the terrain are
  unobserved and NN-filled by the core.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from terp_training import core
from terp_training.sim.lidar import LidarParams, Vlp16
from terp_training.sim.terrain import Terrain
from terp_training.sim.world import HuskyState, HuskyWorld

MODES = ("lidar", "ground_truth")
# Bilinear samples per cell side of the ground-truth grid (its highest is the cell's E).
GROUND_TRUTH_SUBSAMPLES = 3


class Perception:
    """Cost-map frames of a HuskyWorld. Call ``reset()`` at every episode start."""

    def __init__(
        self,
        world: HuskyWorld,
        mode: str = "ground_truth",
        costmap_params: dict[str, Any] | None = None,
        lidar_params: LidarParams | None = None,
        subsamples: int = GROUND_TRUTH_SUBSAMPLES,
        obstacles_in_maps: bool = False,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"perception mode must be one of {MODES}, got {mode!r}")
        if subsamples < 1:
            raise ValueError(f"subsamples must be >= 1, got {subsamples}")
        self.world = world
        self.mode = mode
        self.obstacles_in_maps = obstacles_in_maps  # ground truth only: the LiDAR sees them anyway
        self.costmap_params = dict(costmap_params or {})
        self.costmap = core.TerrainCostmap(self.costmap_params)
        self.lidar = Vlp16(world, lidar_params)
        self.subsamples = subsamples
        params = self.costmap.params
        self.n = int(params["grid_size"])
        self.resolution = float(params["resolution"])
        self.last_scan_points = 0

    def reset(self) -> None:
        """Forgets the map of the previous episode."""
        self.costmap.clear()
        self.last_scan_points = 0

    def mapping(self, state: HuskyState) -> core.CellMapping:
        """Where the frame's cells lie in the world for a robot in `state`."""
        return core.CellMapping.heading_aligned(
            self.n, self.resolution, state.x, state.y, state.yaw
        )

    def update(self, state: HuskyState, rng: np.random.Generator | None = None):
        """The frame at `state` (a TerrainFrame), after a new scan in lidar mode."""
        if self.mode == "lidar":
            # In the sensor's frame and float32, placed by the sensor's pose in the core: the
            # cost-map node's path for a PointCloud2 and its tf, arithmetic included.
            points = self.lidar.scan(rng, frame="sensor").astype(np.float32)
            self.last_scan_points = len(points)
            origin, rot = self.lidar.sensor_origin()
            self.costmap.add_sensor_cloud(points, origin, rot, state.pose, stamp=state.t)
            return self.costmap.compute(state.pose)
        elevation, observed = self.ground_truth_elevation(state)
        return self.costmap.compute_from_elevation(
            elevation, observed, pose=state.pose, reference_z=state.z
        )

    def ground_truth_elevation(self, state: HuskyState) -> tuple[np.ndarray, np.ndarray]:
        """(E [m] relative to the robot's ground height, float32; observed mask), both n x n:
        each cell the highest of `subsamples` x `subsamples` bilinear samples of the true terrain
        (the core's TerrainSampler); a cell with a sample off the terrain is unobserved. With
        `obstacles_in_maps`, the moving obstacles stand in it too, as a LiDAR would see them: a
        cell whose centre lies within a cylinder's radius plus half a cell takes its top."""
        terrain: Terrain | None = self.world.terrain
        assert terrain is not None, "world.reset() first"
        elevation, observed = terrain.sampler().max_elevation(
            self.n, self.resolution, self.subsamples, state.x, state.y, state.yaw, state.z
        )
        cylinders = self.world.obstacle_cylinders() if self.obstacles_in_maps else []
        if cylinders:
            centres = self.mapping(state).centres(self.n, self.n)
            for x, y, _, top, radius in cylinders:
                inside = np.hypot(centres[..., 0] - x, centres[..., 1] - y) <= (
                    radius + 0.5 * self.resolution
                )
                elevation[inside] = np.maximum(elevation[inside], top - state.z)
        return elevation, observed
