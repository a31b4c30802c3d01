#!/usr/bin/env python3
"""rostest: terp_costmap_node turns clouds into an OccupancyGrid with the expected lethal cells,
stops publishing on a stale cloud with the reason, and refuses an unusable model at run time."""

import math
import os
import subprocess
import tempfile
import time
import unittest

import dynamic_reconfigure.client
import numpy as np
import rospy
import rostest
import tf2_ros
from nav_msgs.msg import OccupancyGrid
from ros_test_support import transform
from rosgraph_msgs.msg import Log
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointCloud2, PointField

SENSOR_HEIGHT = 0.6  # [m] velodyne above base_footprint (on the ground)
BOX = (3.0, 3.6, -0.4, 0.4, 1.0)  # x0, x1, y0, y1 [m] in odom, height [m]


def scene_points() -> np.ndarray:
    """Flat ground (z = 0) within 8 m and the top and sides of a box, in the sensor frame."""
    g = np.arange(-8.0, 8.0, 0.1)
    x, y = np.meshgrid(g, g)
    ground = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    x0, x1, y0, y1, h = BOX
    bx, by = np.meshgrid(np.arange(x0, x1, 0.05), np.arange(y0, y1, 0.05))
    top = np.column_stack([bx.ravel(), by.ravel(), np.full(bx.size, h)])
    bz = np.arange(0.0, h, 0.05)
    side = np.array([(x0, yy, zz) for yy in np.arange(y0, y1, 0.05) for zz in bz])
    pts = np.vstack([ground, top, side])
    pts[:, 2] -= SENSOR_HEIGHT
    return pts.astype(np.float32)


class CostmapNodeIO(unittest.TestCase):
    def setUp(self):
        self.grids: list[OccupancyGrid] = []
        self.logs: list[str] = []
        self.received: list[float] = []  # wall time each grid arrived
        rospy.Subscriber("/terp_costmap/costmap", OccupancyGrid, self.on_grid)
        rospy.Subscriber("/rosout", Log, lambda m: self.logs.append(m.msg))
        self.tf = tf2_ros.StaticTransformBroadcaster()
        self.tf.sendTransform(
            [
                transform("odom", "base_footprint", 0.0),
                transform("base_footprint", "velodyne", SENSOR_HEIGHT),
            ]
        )
        self.cloud_pub = rospy.Publisher("/points", PointCloud2, queue_size=2)
        self.points = scene_points()

    def on_grid(self, grid: OccupancyGrid):
        self.grids.append(grid)
        self.received.append(time.time())

    def publish_cloud(self):
        header = rospy.Header(stamp=rospy.Time.now(), frame_id="velodyne")
        self.cloud_pub.publish(point_cloud2.create_cloud_xyz32(header, self.points))

    def cell(self, grid: OccupancyGrid, x: float, y: float) -> int:
        ix = math.floor((x - grid.info.origin.position.x) / grid.info.resolution)
        iy = math.floor((y - grid.info.origin.position.y) / grid.info.resolution)
        self.assertTrue(0 <= ix < grid.info.width and 0 <= iy < grid.info.height, (x, y))
        return grid.data[iy * grid.info.width + ix]

    def test_box_is_lethal_and_ground_free(self):
        deadline = time.time() + 30.0
        while not self.grids and time.time() < deadline:
            self.publish_cloud()
            rospy.sleep(0.1)
        for _ in range(10):  # a few more scans, then read the newest grid
            self.publish_cloud()
            rospy.sleep(0.1)
        self.assertTrue(self.grids, "no cost-map within 30 s")
        grid = self.grids[-1]
        self.assertEqual(grid.header.frame_id, "odom")
        self.assertEqual(len(grid.data), grid.info.width * grid.info.height)
        self.assertEqual(self.cell(grid, 3.3, 0.0), 100, "box not lethal")
        for x, y in [(-3.0, 0.0), (0.0, 3.0), (1.5, -2.0)]:
            self.assertLess(self.cell(grid, x, y), 20, f"ground at ({x}, {y}) not free")

    def newest_grid_after(self, t: float, timeout: float = 20.0) -> OccupancyGrid:
        deadline = time.time() + timeout
        while time.time() < deadline:
            self.publish_cloud()
            rospy.sleep(0.1)
            if self.grids and self.grids[-1].header.stamp.to_sec() > t + 0.5:
                return self.grids[-1]
        self.fail(f"no cost-map within {timeout} s")

    def test_dynamic_reconfigure_changes_the_core_and_rejects_bad_values(self):
        client = dynamic_reconfigure.client.Client("/terp_costmap", timeout=20.0)
        self.assertEqual(self.cell(self.newest_grid_after(time.time()), 3.3, 0.0), 100)
        # With the paper's scaling (no slope term, no step or face rule) the box top scales to
        # 100, which is no longer > c_max: the highest traversable value.
        paper = {"c_max": 100.0, "max_step": 0.0, "max_face": 0.0, "slope_weight": 0.0}
        config = client.update_configuration(paper)
        self.assertEqual(config["c_max"], 100.0)
        self.assertEqual(self.cell(self.newest_grid_after(time.time()), 3.3, 0.0), 99)
        config = client.update_configuration({"unknown_cells": "bogus"})
        self.assertEqual(config["unknown_cells"], "filled", "an invalid value must be refused")
        self.assertEqual(config["c_max"], 100.0)
        client.update_configuration(
            {"c_max": 80.0, "max_step": 0.13, "max_face": 0.15, "slope_weight": 3.0}
        )

    def test_bad_start_up_parameters_stop_the_node_with_the_reason(self):
        for arg, expected in [
            ("_attention_model:=/nowhere/attention.pt", "/nowhere/attention.pt"),
            ("_c_maks:=50", "c_maks"),
            ("_c_max:=150", "c_max"),
        ]:
            name = "bad_costmap_" + str(abs(hash(arg)) % 1000)
            # The node of the workspace sourced first (rosrun would ask which one, and hang up,
            # when a second workspace, e.g. make test-navigation's, also holds this checkout).
            devel = os.environ["CMAKE_PREFIX_PATH"].split(":")[0]
            node = os.path.join(devel, "lib", "terp", "terp_costmap_node")
            run = subprocess.run(
                [node, f"__name:={name}", arg],
                capture_output=True, text=True, timeout=60,
            )  # fmt: skip
            self.assertNotEqual(run.returncode, 0, arg)
            self.assertIn(expected, run.stdout + run.stderr, arg)

    def test_malformed_cloud_is_dropped_with_a_warning(self):
        bad = PointCloud2()
        bad.header = rospy.Header(stamp=rospy.Time.now(), frame_id="velodyne")
        bad.height, bad.width, bad.point_step, bad.row_step = 1, 2, 8, 16
        bad.fields = [
            PointField("x", 0, PointField.FLOAT32, 1),
            PointField("y", 4, PointField.FLOAT32, 1),
        ]
        bad.data = bytes(16)
        deadline = time.time() + 20.0
        while time.time() < deadline and not any("malformed" in m for m in self.logs):
            self.cloud_pub.publish(bad)
            rospy.sleep(0.2)
        self.assertTrue(any("no 'z' field" in m for m in self.logs), self.logs[-5:])

    def test_a_stale_cloud_stops_the_map_and_says_why(self):
        self.newest_grid_after(time.time())
        last_cloud = time.time()  # no cloud from here on
        rospy.sleep(1.0 + 2.5)  # cloud_timeout 1 s, then 2.5 s more
        late = [t for t in self.received if t > last_cloud + 1.0 + 0.5]
        self.assertFalse(late, "a cost-map was published from a stale cloud")
        self.assertTrue(
            any("no cost-map" in m and "cloud_timeout" in m for m in self.logs), self.logs[-5:]
        )
        self.newest_grid_after(time.time())  # fresh clouds bring the map back

    def test_a_model_file_of_random_bytes_is_refused_and_the_old_model_keeps_running(self):
        client = dynamic_reconfigure.client.Client("/terp_costmap", timeout=20.0)
        self.assertEqual(self.cell(self.newest_grid_after(time.time()), 3.3, 0.0), 100)
        with tempfile.NamedTemporaryFile(suffix=".pt", delete=False) as f:
            f.write(os.urandom(4096))
        try:
            config = client.update_configuration({"attention_model": f.name})
        finally:
            os.unlink(f.name)
        self.assertEqual(config["attention_model"], "uniform", "the bad model was taken")
        self.assertTrue(any(f.name in m for m in self.logs), self.logs[-5:])
        self.assertEqual(self.cell(self.newest_grid_after(time.time()), 3.3, 0.0), 100)


if __name__ == "__main__":
    rospy.init_node("costmap_node_io")
    rostest.rosrun("terp", "costmap_node_io", CostmapNodeIO)
