#!/usr/bin/env python3
"""rostest: a 2 s gap in the robot's transform stops terp_costmap_node's map while it lasts, and
the map comes back after it, from the same node."""

import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from nav_msgs.msg import OccupancyGrid
from ros_test_support import Feed, transform
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointCloud2

SENSOR_HEIGHT = 0.6  # [m]
CLOUD_TIMEOUT = 1.0  # [s] costmap_tf_gap.test
GAP = 2.0  # [s]


class CostmapTfGap(unittest.TestCase):
    def setUp(self):
        self.received: list[float] = []
        rospy.Subscriber("/terp_costmap/costmap", OccupancyGrid, self.on_grid)
        self.static = tf2_ros.StaticTransformBroadcaster()
        self.static.sendTransform(transform("base_footprint", "velodyne", SENSOR_HEIGHT))
        self.tf = tf2_ros.TransformBroadcaster()
        self.cloud_pub = rospy.Publisher("/points", PointCloud2, queue_size=2)
        g = np.arange(-8.0, 8.0, 0.2)
        x, y = np.meshgrid(g, g)
        self.points = np.column_stack(
            [x.ravel(), y.ravel(), np.full(x.size, -SENSOR_HEIGHT)]
        ).astype(np.float32)
        self.tf_on = True
        self.feed = Feed(self.publish, 10.0)

    def tearDown(self):
        self.feed.stop()

    def on_grid(self, _grid: OccupancyGrid):
        self.received.append(time.time())

    def publish(self):
        if self.tf_on:
            self.tf.sendTransform(transform("odom", "base_footprint", 0.0))
        header = rospy.Header(stamp=rospy.Time.now(), frame_id="velodyne")
        self.cloud_pub.publish(point_cloud2.create_cloud_xyz32(header, self.points))

    def grids_between(self, t0: float, t1: float) -> int:
        return sum(t0 < t <= t1 for t in self.received)

    def test_no_map_during_the_gap_and_the_map_after_it(self):
        deadline = time.time() + 30.0
        while not self.received and time.time() < deadline:
            rospy.sleep(0.1)
        self.assertTrue(self.received, "no cost-map within 30 s")
        gap_start = time.time()
        self.tf_on = False
        rospy.sleep(GAP)
        gap_end = time.time()
        self.tf_on = True
        rospy.sleep(3.0)
        # Clouds without a transform are dropped; once the newest used cloud is older than
        # cloud_timeout, no map (0.5 s more for the node's 5 Hz timer and delivery).
        self.assertEqual(
            self.grids_between(gap_start + CLOUD_TIMEOUT + 0.5, gap_end), 0, "a map from no pose"
        )
        self.assertGreater(self.grids_between(gap_end, gap_end + 3.0), 0, "no map after the gap")


if __name__ == "__main__":
    rospy.init_node("costmap_tf_gap")
    rostest.rosrun("terp", "costmap_tf_gap", CostmapTfGap)
